// Watching the nodes of a domain through their NodeStatus samples: what iterum run's
// progress line and `iterum monitor` read.
#pragma once

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/config.hpp"

namespace iterum::msg {  // the generated DDS types stay out of the command line's headers
class NodeStatus;
class TrialRecord;
}  // namespace iterum::msg
namespace iterum::nodes {
struct TrialFigures;  // components/messages.hpp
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
  // trial_records: also read the controller's trial records (the newest only: a watcher
  // never holds back the controller's writer), for take_record().
  explicit StatusWatcher(const config::DdsConfig& dds, bool trial_records = false);
  ~StatusWatcher();
  // Takes every status that arrived; returns the newest per role (and host).
  const std::map<std::string, NodeView>& poll();
  bool wait(double timeout_s);  // until a status arrives
  // The run followed: the newest one a supervisor reported starting or running (0: none yet).
  std::uint64_t run() const;
  // Every finished trial's figures of run() that a supervisor status reported, in order
  // (from the one in progress when this watcher joined on).
  const std::vector<nodes::TrialFigures>& trials() const;
  // The newest trial record of run() that arrived since the last call (false: none).
  bool take_record(msg::TrialRecord& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::map<std::string, NodeView> nodes_;
};

// A run's trial progress, from the node that drives its loop (the controller; the plant
// when there is none): in lockstep every node is in the same trial, and their status
// samples are published at different moments, so per-node percentages disagree.
struct RunProgress {
  std::uint64_t run_id = 0;
  unsigned trial = 0, trials = 0;
  double fraction_of_trial = 0.0;  // 0..1
  std::string role;                // of the node it comes from
};
// One per running run, by run id.
std::vector<RunProgress> run_progress(const std::map<std::string, NodeView>& nodes);

// A node's state as shown: "silent" for a running node whose last status is over 3 s old.
std::string shown_state(const NodeView& v, std::chrono::steady_clock::time_point now);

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
