// The supervisor's experiment logic: the learning law between trials, the per-trial
// figures, and the results. Shared by the supervisor node and the in-process runner.
#pragma once

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "core/config.hpp"
#include "core/roles.hpp"
#include <map>

#include "learning/p_type_ilc.hpp"
#include "learning/predictive_ilc.hpp"
#include "learning/repetitive_control.hpp"
#include "supervisor/results.hpp"
#include "supervisor/tuning.hpp"

namespace iterum::supervisor {

class Experiment {
 public:
  // out_dir empty: no files (used by tests that only need the figures).
  Experiment(const config::ExperimentConfig& cfg, const std::string& out_dir, std::FILE* progress);

  roles::LearningUpdate initial_update() const;

  // Figures of a finished trial; writes its files and prints its line.
  TrialSummary record(const roles::TrialData& data);

  // The update learned from `data` for trial `apply_to_trial`. Returns nullopt (and the
  // reason in *why) when the learning law rejects the data: the caller keeps the last
  // good update.
  std::optional<roles::LearningUpdate> learn(const roles::TrialData& data, int apply_to_trial, std::string* why);

  // The update to re-issue when learn() rejected one: the last applied in a trial within
  // the guard's error bound (or the initial one), for trial apply_to_trial.
  roles::LearningUpdate last_good_update(int apply_to_trial) const;

  void finish(const std::string& mode, double wall_time_s, const std::string& status);
  const std::vector<GuardEvent>& guard_events() const { return guard_events_; }
  const std::vector<TrialSummary>& trials() const { return trials_; }

 private:
  const config::ExperimentConfig& cfg_;
  std::unique_ptr<ResultsWriter> writer_;
  std::FILE* progress_;
  // The learned feedforward applied in a trial: what this supervisor sent for it.
  Eigen::VectorXd applied_feedforward(const roles::TrialData& d) const;

  std::optional<learning::PTypeIlc> ilc_;
  std::optional<learning::RepetitiveControl> rc_;
  Eigen::VectorXd rc_input_two_back_, rc_error_two_back_;  // u_{i-1}, e_{i-1} of (5.3)
  std::map<int, roles::LearningUpdate> issued_;            // by the trial they were learned from
  // Chapter 6: (6.20) on the lifted nominal model, precomputed once; the lifted window
  // maps u(0..N-1) to y(r..r+N-1), r the relative degree.
  std::optional<learning::LiftedModel> lifted_;
  std::optional<learning::PredictiveIlc> pilc_;
  std::optional<learning::PredictiveIlcObserver> pilc_observer_;
  int relative_degree_ = 1;
  // Chapter 4: the fit after the ILC trials, and what phase 3 measured.
  std::optional<PidTuning> tuning_;
  Phase3 phase3_;
  std::vector<TrialSummary> trials_;
  // The learning guard (config::LearningGuard): why `u` must not be applied ("" : it may).
  std::string guard(const roles::TrialData& d, const roles::LearningUpdate& u) const;
  std::vector<GuardEvent> guard_events_;
  std::optional<roles::LearningUpdate> good_;
  bool learning_suspended_ = false;
};

}  // namespace iterum::supervisor
