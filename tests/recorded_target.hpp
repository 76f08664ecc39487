// A target that cannot speak DDS, simulated for the iterum learn tests: the in-process
// plant and controller roles driven one trial at a time, as run_trials drives them, with
// the update the last iterum learn call wrote; its trials leave as recorded-trial CSVs.
#pragma once

#include <string>

#include "core/config.hpp"
#include "core/roles.hpp"
#include "supervisor/recorded_trial.hpp"
#include "supervisor/results.hpp"
#include "test_util.hpp"

namespace iterum::test {

class RecordedTarget {
 public:
  explicit RecordedTarget(const config::ExperimentConfig& cfg) : cfg_(cfg), plant_(cfg), ctl_(cfg) {}

  // Runs `trial` with the signals of the update file at `update_csv`; returns its record.
  const roles::TrialData& run(int trial, const std::string& update_csv) {
    const roles::LearningUpdate u = supervisor::read_update_csv(update_csv, cfg_);
    const int n = ctl_.samples_per_trial();
    plant_.begin_trial(trial);
    ctl_.begin_trial(trial, u);
    for (int k = 0; k < n; ++k) {
      const double control_V = ctl_.step(k, plant_.measure_m());
      if (k + 1 < n) plant_.apply(control_V);
    }
    return ctl_.record();
  }

  // The trial just run, exported as the target's recorded-trial CSV at `path`.
  std::string export_trial(const std::string& path) const {
    supervisor::write_file_atomically(path, supervisor::recorded_trial_csv(cfg_, ctl_.record()));
    return path;
  }

 private:
  const config::ExperimentConfig& cfg_;
  roles::PlantRole plant_;
  roles::ControllerRole ctl_;
};

inline config::ExperimentConfig shipped_config(const std::string& name, const std::vector<std::string>& sets) {
  return config::load_config(source_dir() + "/configs/" + name, config::parse_overrides(sets));
}

}  // namespace iterum::test
