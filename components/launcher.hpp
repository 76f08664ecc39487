// Starts the three nodes as child processes on this machine, watches them, and stops
// them all when one fails, on Ctrl-C, or when the launcher itself dies.
#pragma once

#include <atomic>
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/child_process.hpp"
#include "core/config.hpp"

namespace iterum::launcher {

struct LaunchOptions {
  std::string executable;               // this binary
  std::string config_path;
  std::vector<std::string> node_args;   // passed to every node (e.g. --set k=v)
  std::string out_dir;
  std::uint64_t run_id = 0;
  const std::atomic<bool>* stop = nullptr;
  const config::ExperimentConfig* config = nullptr;  // for the progress line (its DDS settings, trials)
  // false: each node's output goes to out_dir/logs/<role>.log and the terminal shows one
  // progress line; true: the nodes write to the terminal.
  bool verbose = false;
  // A dead supervisor is restarted this many times; it resumes from its journal. So is a
  // dead controller when the config lets the plant wait for one (dds.controller_resume_s).
  int supervisor_restarts = 3;
};

// Starts args[0] with args as a child that dies with this process (PR_SET_PDEATHSIG);
// its stdout and stderr are appended to `log` ("" : this process's own). Not started():
// why is printed and appended to the log.
child_process::Child spawn(const std::vector<std::string>& args, const std::string& log);

// Returns 0 when every node finished cleanly, 1 (naming the node, with the end of its
// log) when one failed, 130 when interrupted.
int launch_local(const LaunchOptions& opt);

}  // namespace iterum::launcher
