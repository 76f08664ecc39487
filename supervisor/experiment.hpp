// The supervisor's experiment logic: the learning law between trials (through the
// LearningLaw registry), the learning guard, the per-trial figures, and the results.
// Shared by the supervisor node and the in-process runner. What happens is reported to an
// ExperimentObserver, never printed: the node turns it into samples, the in-process runner
// into its log and progress line.
#pragma once

#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/config.hpp"
#include "core/roles.hpp"
#include "supervisor/learning_law.hpp"
#include "supervisor/results.hpp"

namespace iterum::supervisor {

// What an Experiment reports as it goes.
class ExperimentObserver {
 public:
  virtual ~ExperimentObserver() = default;
  virtual void trial_recorded(const TrialSummary& /*s*/) {}
  // The learning guard acted; `text` is the sentence for a person.
  virtual void guard_event(const GuardEvent& /*e*/, const std::string& /*text*/) {}
  // A result the run produced between trials (the PID tuner's fit, the identification).
  virtual void result(const std::string& /*text*/) {}
};

// The log lines of a run (core/log, info), as the supervisor has always written them: one
// line per trial, each guard event and each result line.
class LogObserver : public ExperimentObserver {
 public:
  explicit LogObserver(const config::ExperimentConfig& cfg) : cfg_(cfg) {}
  void trial_recorded(const TrialSummary& s) override;
  void guard_event(const GuardEvent& e, const std::string& text) override;
  void result(const std::string& text) override;

 private:
  const config::ExperimentConfig& cfg_;
};

class Experiment {
 public:
  // out_dir empty: no files (used by tests that only need the figures). observer may be
  // nullptr; it must outlive the Experiment.
  Experiment(const config::ExperimentConfig& cfg, const std::string& out_dir, ExperimentObserver* observer);
  Experiment(const config::ExperimentConfig& cfg, const std::string& out_dir, std::nullptr_t)  // reports nowhere
      : Experiment(cfg, out_dir, static_cast<ExperimentObserver*>(nullptr)) {}

  roles::LearningUpdate initial_update() const;

  // Figures of a finished trial; writes its files and reports it.
  TrialSummary record(const roles::TrialData& data);

  // The update learned from `data` for trial `apply_to_trial`. Returns nullopt (and the
  // reason in *why) when the learning law rejects the data: the caller keeps the last
  // good update.
  std::optional<roles::LearningUpdate> learn(const roles::TrialData& data, int apply_to_trial, std::string* why);

  // The update to re-issue when learn() rejected one: the last applied in a trial within
  // the guard's error bound (or the initial one), for trial apply_to_trial.
  roles::LearningUpdate last_good_update(int apply_to_trial) const;

  void finish(const std::string& mode, double wall_time_s, const std::string& status);
  // A distributed run: what the nodes saw of the domain, for the summary (before finish()).
  void set_domain_health(DomainHealth h) {
    if (writer_) writer_->set_domain_health(std::move(h));
  }
  const std::vector<GuardEvent>& guard_events() const { return guard_events_; }
  const std::vector<TrialSummary>& trials() const { return trials_; }
  // The law's cross-trial state (LearningLaw::save_state; empty without a law).
  std::vector<double> law_state() const { return law_ ? law_->save_state() : std::vector<double>{}; }
  const LearningLaw* law() const { return law_.get(); }  // nullptr: nothing learned between trials

 private:
  const config::ExperimentConfig& cfg_;
  std::unique_ptr<ResultsWriter> writer_;
  ExperimentObserver* observer_;
  std::unique_ptr<LearningLaw> law_;  // nullptr: nothing learned between trials
  // The learned feedforward applied in a trial: what this supervisor sent for it.
  Eigen::VectorXd applied_feedforward(const roles::TrialData& d) const;
  void guard_event(int trial, const std::string& reason, const std::string& text);

  std::map<int, roles::LearningUpdate> issued_;  // by the trial they were learned from
  std::vector<TrialSummary> trials_;
  // The learning guard (config::LearningGuard): why `u` must not be applied ("" : it may).
  std::string guard(const roles::TrialData& d, const roles::LearningUpdate& u) const;
  static std::string guard_axis(const config::ExperimentConfig& axis, const roles::TrialData& d,
                                const roles::LearningUpdate& u);
  std::vector<GuardEvent> guard_events_;
  std::optional<roles::LearningUpdate> good_;
  bool learning_suspended_ = false;
};

}  // namespace iterum::supervisor
