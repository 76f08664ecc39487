// The one interface every trial-to-trial learning law is driven through (the learning
// supervisor's side of ros2_control's controller interface, and IterativeLearningControl2.jl's
// init/compute_input): built once per run from the config (lifted matrices, factorisations
// and filters precomputed then), then per trial one record in, the next trial's update out.
// The pure algorithms live in learning/; a law here adapts one of them to the trial record.
// Laws that adapt per sample inside the servo loop (online RBF, RLS feedforward) are the
// controller's (core/roles.hpp), not laws of this interface.
//
// Adding a law: its algorithm in learning/, its config section reader in core/, a class
// implementing LearningLaw in supervisor/laws/, and one line in supervisor/laws/registry.cpp
// (README, "Adding a learning law").
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/config.hpp"
#include "core/roles.hpp"
#include "supervisor/convergence.hpp"
#include "supervisor/results.hpp"

namespace iterum::supervisor {

// What a law learns from: the finished trial and the learned feedforward that was applied
// in it (what the supervisor sent; zeros when none).
struct TrialInput {
  const roles::TrialData& data;
  const Eigen::VectorXd& applied_feedforward;
};

class LearningLaw {
 public:
  enum class Outcome {
    kLearned,     // next holds the learned update; the learning guard judges it
    kValidation,  // next is not learned but prescribed (a validation trial): issued as it is
    kProbe,       // next is a prescribed probe rollout the law measures (model-free ILC): the
                  // supervisor's limit checks (end stops, input_max, finiteness) still apply;
                  // a probe they refuse stops learning (the law cannot go on without it)
    kRejected,    // nothing to apply; *why says why, the last good update stays
  };

  virtual ~LearningLaw() = default;

  // The update of trial 1, before anything was learned (empty vectors: none).
  virtual roles::LearningUpdate initial_update() const { return {}; }

  // The update for next.apply_to_trial from the trial just finished. next arrives with its
  // trials set and its vectors empty.
  virtual Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) = 0;

  // Whether the learning guard judges the record of `trial` (its error against trial 1's):
  // a validation trial (the tuner's phase 3) is not learning, and its error says nothing
  // about the law.
  virtual bool judged_by_guard(int /*trial*/) const { return true; }

  // The role of `trial` in the law's iterations, for trials.csv's rollout column ("" : the
  // law has no probe rollouts, and trials.csv no such column). Fixed by the trial number.
  virtual const char* rollout(int /*trial*/) const { return ""; }

  // After each trial's figures are known (the tuner measures its phases here), with the
  // learned feedforward applied in it as in update(). Returns a line for the progress output
  // ("" for none); results_dir "" means no files.
  virtual std::string recorded(const TrialInput& /*in*/, const std::vector<TrialSummary>& /*trials*/,
                               const std::string& /*results_dir*/) {
    return "";
  }

  // The law's cross-trial state as numbers and back (what a law carries from one trial to
  // the next beyond the record: RC's previous period, the tuner's fit). restore_state
  // throws std::invalid_argument on a state of another shape. A fresh law given the saved
  // state of another continues exactly as that one would.
  virtual std::vector<double> save_state() const { return {}; }
  virtual void restore_state(const std::vector<double>& state) {
    if (!state.empty()) throw std::invalid_argument("this learning law carries no state");
  }
};

// The registry (supervisor/laws/registry.cpp): the configured law, or nullptr when the
// config learns nothing between trials (law: none, or only the controller's online RBF).
std::unique_ptr<LearningLaw> make_learning_law(const config::ExperimentConfig& cfg);

// The law's convergence condition, as iterum check and iterum run evaluate it before a run
// (applies = false: the law has none).
ConvergenceReport law_convergence(const config::ExperimentConfig& cfg);

}  // namespace iterum::supervisor
