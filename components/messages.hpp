// Conversions between the roles' types and the IDL messages, and the texts the nodes
// publish (run events, status messages). Pure: no DDS entity, unit-tested.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "components/loop_stats.hpp"
#include "core/roles.hpp"
#include "iterum.h"
#include "supervisor/results.hpp"

namespace iterum::nodes {

roles::LearningUpdate to_update(const msg::LearningUpdate& m);
void to_message(const roles::LearningUpdate& u, std::uint64_t run, msg::LearningUpdate& m);
void to_message(const roles::TrialData& d, std::uint64_t run, msg::TrialRecord& m);

// A status saying that `role` runs in `run`.
bool is_running(const msg::NodeStatus& s, const char* role, std::uint64_t run);
// Who sent a status: host:pid.
std::string identity(const msg::NodeStatus& s);

msg::RunEvent run_event(std::uint64_t run, const std::string& role, int trial, msg::RunEventKind kind,
                        const std::string& text);

// The plant's summary lines at its end (real time: how many actuations it held).
std::string loop_summary_text(const components::LatencySummary& l);
std::string held_summary_text(long held, long steps, long held_after_late_start, double worst_wake_late_s);
// The controller's, with several plant nodes: the spread of one step's measurements' arrivals.
std::string axis_skew_text(const components::LatencySummary& l, std::size_t plant_nodes);

// What the supervisor's status says of a finished trial, as its trial line prints it.
struct TrialFigures {
  int trial = 0;
  double e_max = 0.0, e_rms = 0.0;  // rounded to the trial line's 4 decimals
  std::string unit;                 // "" for the plant's own unit ("1")
  long long held_actuations = 0;    // actuations the plant held in the trial (real time)
};
// The figures of a trial of `run` newer than `shown`, if the status carries one.
std::optional<TrialFigures> finished_trial(const msg::NodeStatus& s, std::uint64_t run, int shown);

// The tracking error e = x_d - x of a trial record, sample by sample, in metres (the web
// monitor's e(t)); empty when the record's signals differ in length. The one place a
// watcher reads a record's signals.
std::vector<double> trial_error(const msg::TrialRecord& m);

// A peer presumed dead because silent (the supervisor's PeerWatch).
std::string presumed_dead_text(const std::string& role, double silent_s, unsigned trial, unsigned step);

}  // namespace iterum::nodes
