// The factories of the learning laws of supervisor/laws/, for the registry (registry.cpp).
#pragma once

#include <memory>
#include <string>

#include "learning/p_type_ilc.hpp"  // UpdateStatus
#include "plant/lti_plant.hpp"
#include "supervisor/learning_law.hpp"

namespace iterum::supervisor::laws {

std::unique_ptr<LearningLaw> make_p_type_ilc(const config::ExperimentConfig& cfg);
std::unique_ptr<LearningLaw> make_repetitive_control(const config::ExperimentConfig& cfg);
std::unique_ptr<LearningLaw> make_predictive_ilc(const config::ExperimentConfig& cfg);
std::unique_ptr<LearningLaw> make_filtered_ilc(const config::ExperimentConfig& cfg);
ConvergenceReport check_filtered_ilc(const config::ExperimentConfig& cfg);
std::unique_ptr<LearningLaw> make_gradient_ilc(const config::ExperimentConfig& cfg);
ConvergenceReport check_gradient_ilc(const config::ExperimentConfig& cfg);
std::unique_ptr<LearningLaw> make_norm_optimal_ilc(const config::ExperimentConfig& cfg);
ConvergenceReport check_norm_optimal_ilc(const config::ExperimentConfig& cfg);
std::unique_ptr<LearningLaw> make_model_free_ilc(const config::ExperimentConfig& cfg);
ConvergenceReport check_model_free_ilc(const config::ExperimentConfig& cfg);
// Chapter 4's three phases around the configured law (`inner`, learning in phase 1).
// Several axes learning each on its own: make_one per axis (that axis' config), the
// updates stacked (supervisor/laws/per_axis_law.cpp).
std::unique_ptr<LearningLaw> make_per_axis(const config::ExperimentConfig& cfg,
                                           std::unique_ptr<LearningLaw> (*make_one)(const config::ExperimentConfig&));
// Two axes' laws (make_per_axis) and learning.cross_coupling on their synchronisation error
// (supervisor/laws/cross_coupled_law.cpp).
std::unique_ptr<LearningLaw> make_cross_coupled(const config::ExperimentConfig& cfg, std::unique_ptr<LearningLaw> per_axis);
std::unique_ptr<LearningLaw> make_pid_tuner(const config::ExperimentConfig& cfg, std::unique_ptr<LearningLaw> inner);

// An algorithm's status as a law's outcome, with the reason the supervisor logs.
inline LearningLaw::Outcome outcome(learning::UpdateStatus status, std::string* why) {
  if (status == learning::UpdateStatus::kOk) return LearningLaw::Outcome::kLearned;
  if (why) *why = status == learning::UpdateStatus::kNonFinite ? "non-finite samples" : "wrong record length";
  return LearningLaw::Outcome::kRejected;
}

// The lifted window u(0..N-r-1) -> y(r..N-1) of the model-based laws (gradient,
// norm-optimal): the record's learned signal (the reference offset the loop ran, or the
// feedforward applied) and error in, step(u_i, e_i, u_next) -> UpdateStatus, and the next
// signal out, the samples past the window keeping its last value.
struct LiftedWindow {
  int relative_degree = 1;
  bool on_reference = false;  // a feedback loop's reference offset, else the learned feedforward
  template <class Step>
  LearningLaw::Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why, Step&& step) const {
    const Eigen::Index n = in.data.samples(), len = n - relative_degree;
    const Eigen::VectorXd u_i = (on_reference ? in.data.reference_offset_m : in.applied_feedforward).head(len);
    const Eigen::VectorXd e_i = in.data.error_m().segment(relative_degree, len);
    Eigen::VectorXd u_next(len);
    const learning::UpdateStatus status = step(u_i, e_i, u_next);
    if (status == learning::UpdateStatus::kOk) {
      Eigen::VectorXd& out = on_reference ? next.reference_offset_m : next.feedforward_V;
      out = Eigen::VectorXd::Constant(n, u_next[len - 1]);
      out.head(len) = u_next;
    }
    return outcome(status, why);
  }
};

// A nominal LTI model as the model-based laws use it: its delay-free discrete realisation,
// its Markov parameters over a trial and its relative degree r (the lifted window maps
// u(0..N-1) to y(r..r+N-1)). Throws std::invalid_argument, naming `law`, when r does not
// fit the trial.
struct NominalLti {
  plant::StateSpace d;
  Eigen::VectorXd g;
  int relative_degree = 0;
};
NominalLti nominal_lti(const config::LtiConfig& model, const config::ExperimentConfig& cfg, const char* law);
// The same for the reference offset of a feedback loop: the loop's linear part under its PID
// (learned_response) and a state-space realisation of it (learning::realise_markov), so
// that an O(N n^2) law runs on it. Throws std::invalid_argument, naming `law`, when the
// plant has no linear part, r does not fit, or no low-order realisation matches it.
NominalLti loop_nominal(const config::ExperimentConfig& cfg, const char* law);

// State vectors: Eigen vectors appended to and read back from one std::vector<double>.
void append(std::vector<double>& out, const Eigen::VectorXd& v);
Eigen::VectorXd take(const std::vector<double>& in, std::size_t& at);  // throws std::invalid_argument

}  // namespace iterum::supervisor::laws
