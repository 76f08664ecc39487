// Watching the nodes of a domain through their NodeStatus samples: what iterum run's
// progress line and `iterum monitor` read.
#pragma once

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "core/config.hpp"

namespace iterum::msg {
class NodeStatus;
}

namespace iterum::monitor {

struct NodeView {
  std::string role, host, state, unit, message;
  std::uint64_t run_id = 0;
  unsigned pid = 0, trial = 0, trials = 0, step = 0, samples_per_trial = 0;
  double e_max = 0, e_rms = 0;  // NaN when the node has none
  std::uint64_t dropped = 0, held_actuations = 0;
  double loop_p50_us = 0, loop_p99_us = 0, loop_max_us = 0;
  std::chrono::steady_clock::time_point seen;  // when the last status arrived
};

// Joins the domain as a read-only participant (DDS Security identity "monitor").
class StatusWatcher {
 public:
  explicit StatusWatcher(const config::DdsConfig& dds);
  ~StatusWatcher();
  // Takes every status that arrived; returns the newest per role (and host).
  const std::map<std::string, NodeView>& poll();
  bool wait(double timeout_s);  // until a status arrives

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::map<std::string, NodeView> nodes_;
};

struct MonitorOptions {
  double duration_s = 0.0;  // 0: until interrupted
  bool once = false;        // print one table after discovery (duration_s, default 3 s) and exit
  std::FILE* out = stdout;
};

// `iterum monitor`: a table of every node on the domain, redrawn once a second on a
// terminal (a new table per second otherwise). Returns 0, or 1 when no node was seen.
int run_monitor(const config::DdsConfig& dds, const MonitorOptions& opt, const std::atomic<bool>& stop);

// The table itself (tests, the launcher's failure report): a line of trial progress per
// running run, then a row per node, fixed-width columns, every row at most `width` wide
// (longer cells end in "~"; the message takes what is left).
std::string format_table(const std::map<std::string, NodeView>& nodes, std::chrono::steady_clock::time_point now,
                         std::size_t width = 160);

}  // namespace iterum::monitor
