// Results of a run on disk. Every file is written whole: to a temporary name in the
// same directory, then renamed, so an interrupted run leaves only complete files.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/roles.hpp"
#include "learning/metrics.hpp"

namespace iterum::supervisor {

struct TrialSummary {
  int trial = 0;
  learning::TrackingMetrics metrics;  // in the config's output unit, over every axis
  std::vector<learning::TrackingMetrics> axis_metrics;  // each axis' (several axes only)
  std::optional<learning::TrackingMetrics> sync_metrics;  // e1 - e2 of two synchronised axes
  int lag_trials = 0;                 // trials between the record learned from and this one, minus one
  int held_actuations = 0;
  roles::LimitCounts limits;          // what the plant's limits did in the trial
  double wall_time_s = 0.0;
  Eigen::VectorXd final_estimates;    // online estimates at the trial's last sample (if any)
  // The trial's role for a law with probe rollouts (LearningLaw::rollout: learn,
  // probe_mean, probe_perturbed; held after learning stopped); "" for every other law.
  std::string rollout;
};

// An update the learning guard kept from the plant.
struct GuardEvent {
  int trial = 0;  // learned from
  std::string reason;
};

// A participant, not the expected peer, that wrote (or matched a writer) on a topic a
// node reads (SECURITY.md, "Foreign writers").
struct ForeignWriterSeen {
  std::string node;      // the node that saw it: plant, controller, supervisor
  std::string topic;     // e.g. iterum/actuation
  std::string writer;    // its participant (GUID prefix)
  std::string expected;  // the role expected to write the topic
  int first_trial = 0;   // the trial in progress when first seen (0: before the first)
  std::uint64_t samples = 0;  // its samples dropped (0: a matched writer that wrote nothing)
};

// What the nodes of a distributed run saw of their DDS domain.
struct DomainHealth {
  std::string policy;  // dds.foreign_writers: warn, fail, ignore
  std::vector<ForeignWriterSeen> foreign_writers;
  std::map<std::string, std::uint64_t> dropped;  // samples each node dropped (invalid, stale, foreign, late)
  int dropped_warn = 0;                          // dds.dropped_samples_warn
};

// The columns of a trial's CSV (trial_NNN.csv) for this config: time_s, then per axis its
// signals named by signals: and the output unit (several axes: NAME_AXIS_UNIT).
std::vector<std::string> trial_columns(const config::ExperimentConfig& cfg);

// Writes `content` to `path` atomically (temp file + rename). Throws std::runtime_error.
void write_file_atomically(const std::string& path, const std::string& content);
// The same in two steps, for a file a library writes by name (archive.hpp's run.mat): the
// temporary name to write `path` under (same directory, hidden, this process'), then,
// once it is closed, make it durable and rename it to `path` (on failure it is removed).
std::string temporary_path(const std::string& path);
void rename_into_place(const std::string& tmp, const std::string& path);

class ResultsWriter {
 public:
  // Creates `dir` (and parents) and writes config.yaml. Throws std::runtime_error.
  ResultsWriter(std::string dir, const config::ExperimentConfig& cfg);

  const std::string& dir() const { return dir_; }
  void write_trial(const roles::TrialData& data, const TrialSummary& summary);
  void write_summary(const std::string& mode, double wall_time_s, const std::string& status);
  void set_guard_events(std::vector<GuardEvent> e) { guard_events_ = std::move(e); }
  // Distributed runs: summary.json's foreign_writers and dropped_samples.
  void set_domain_health(DomainHealth h) { health_ = std::move(h); }

 private:
  std::vector<GuardEvent> guard_events_;
  std::optional<DomainHealth> health_;
  std::string dir_;
  const config::ExperimentConfig& cfg_;
  std::vector<TrialSummary> trials_;
};

}  // namespace iterum::supervisor
