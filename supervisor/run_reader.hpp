// A finished (or interrupted) results directory read once: summary.json, trials.csv,
// timing.csv and the shape of the per-sample files. Used by the report (plots, tables) and
// by the thesis figures (reproduction.hpp). Never throws: what cannot be read is absent.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace iterum::supervisor {

// One row of trials.csv, with its wall time from timing.csv.
struct TrialRow {
  int trial = 0;
  double e_max = 0, e_rms = 0;  // in the run's output unit
  int lag = 0, held = 0;        // lag_trials, held_actuations (0 when the row has none)
  long saturated = 0;           // samples the plant saturated the input (0 when the row has none)
  double wall_s = -1;           // from timing.csv; < 0 unknown
  std::string rollout;          // the rollout column (a law with probe rollouts); "" without
};

// A per-sample file's header, and for each column whether any sample is non-zero.
struct CsvShape {
  std::vector<std::string> columns;
  std::vector<bool> nonzero;
  long rows = 0;
  double first = 0, last = 0;  // of the first column (time)
  // The 1-based (gnuplot) column whose name starts with `prefix`, 0 if none.
  int index(const std::string& prefix) const;
  // A trial file's (first axis') output and input columns, whatever the config named them.
  int output_column() const;
  int input_column() const;
};

struct RunData {
  std::string dir;
  nlohmann::json summary = nlohmann::json::object();  // summary.json; {} when absent
  std::string summary_error;                           // why summary.json could not be parsed
  bool has_trials_csv = false;
  std::vector<TrialRow> trials;  // in file order
  bool has_rollouts = false;     // trials.csv has a rollout column (learn, probe_mean, ...)
  // From summary.json ("" / the fallback when absent). unit, failing that, from the last
  // trial's header (error_<unit>); samples_per_trial, failing that, its row count.
  std::string experiment, config_file, mode, timing, status, unit;
  int trials_planned = -1;
  double wall_time_s = -1;
  double sample_time_s = 0;
  long samples_per_trial = 0;
  CsvShape last_trial;  // the last trial's trial_NNN.csv (empty when it has none)

  bool has_file(const std::string& name) const;  // a regular file in dir
  // The row of trial `t` (the last such row), nullptr when it did not run.
  const TrialRow* find_trial(int t) const;
  // summary.json's number at `key`, `fallback` when it has none.
  double summary_number(const char* key, double fallback) const;
};

// "trial_007.csv" for ("trial", 7), "estimates_003.csv" for ("estimates", 3).
std::string trial_file(const char* stem, int trial);

// The whole file, "" when it cannot be read.
std::string read_text_file(const std::string& path);

CsvShape scan_csv(const std::string& path);

// Columns `cols` (1-based) of a per-sample file, every `step`th sample from the first; a
// field that is not a number (or is missing) is NaN.
std::vector<std::vector<double>> read_columns(const std::string& path, const std::vector<int>& cols, long step);

RunData read_run(const std::string& dir);

}  // namespace iterum::supervisor
