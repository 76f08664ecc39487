// Chapter 4, phase 2: from the last ILC trial, the PID2 that reproduces the ILC's effect
// (4.4)-(4.12), and the final PID = PID1 + PID2 (4.13).
#pragma once

#include <optional>
#include <string>

#include "core/config.hpp"
#include "core/roles.hpp"
#include "learning/nonlinear_equivalent.hpp"
#include "learning/pid_autotuner.hpp"
#include "learning/step_metrics.hpp"

namespace iterum::supervisor {

// tuning.equivalent: both: the nonlinear equivalent PID_eq[e] + u_nl(x_d, v_d), PID_eq = PID1 +
// its PID2, fitted beside the linear PID on the same trial (learning/nonlinear_equivalent.hpp).
struct NonlinearTuning {
  learning::EquivalentTerms terms;
  learning::EquivalentFitResult fit;
  learning::FinalPid final_pid;
  bool usable() const {
    return fit.status == learning::PidFitStatus::kOk && final_pid.status == learning::FinalPidStatus::kOk;
  }
};

struct PidTuning {
  learning::PidTheta pid1;
  learning::PidFitResult fit;
  learning::FinalPid final_pid;
  bool usable() const {
    return fit.status == learning::PidFitStatus::kOk && final_pid.status == learning::FinalPidStatus::kOk;
  }
  // The gains phase 3 validates: the final PID, or PID1 again when the fit is not usable.
  learning::PidTheta validated() const { return usable() ? final_pid.gains : pid1; }
  std::optional<NonlinearTuning> nonlinear;  // tuning.equivalent: both
  // A learner that compensates an input delay of N samples (chapter 5's RC, N from its
  // assumed delay): the same fit with e read N samples later, e(k + N) (wrapping over the
  // period: the learned cycle is periodic), i.e. the error the input at k first moves.
  // Not a controller that can run (it needs the error N samples ahead): it measures how
  // much of the learned control is a PID of the error once the delay is taken out.
  std::optional<learning::PidFitResult> delay_compensated_fit;
  int delay_samples = 0;
};

// Phase 3's step-setpoint sequence over a trial of n samples.
Eigen::VectorXd step_sequence_m(const config::TuningConfig& t, double sample_time_s, Eigen::Index n);

// Rise, settling, overshoot and errors of each step of a trial on the step sequence.
std::vector<learning::StepResponseMetrics> step_metrics(const config::TuningConfig& t, double sample_time_s,
                                                        const roles::TrialData& trial);

// e = x_d - y (the error to the original reference, µm) and Δu = u - PID1[e] - u_ff,fixed: the
// part of the control that the learner produced, through PID1 for a reference adjustment
// (Figure 4.3(a)) or directly as a learned feedforward (chapter 5's RC). u_ff,fixed is the
// controller's own feedforward: the record's feedforward less the learned one applied in it.
PidTuning tune_pid(const config::ExperimentConfig& cfg, const roles::TrialData& last,
                   const Eigen::VectorXd& learned_feedforward_V);

// The input delay (samples) the learner compensates: chapter 5's RC's assumed one; 0: none.
int compensated_delay_samples(const config::ExperimentConfig& cfg);

// The nonlinear equivalent's feedforward u_nl along the configured x_d (V per sample).
Eigen::VectorXd nonlinear_feedforward_V(const config::ExperimentConfig& cfg, const NonlinearTuning& t);

// pid_tuning.json in dir (if not empty); returns the line to print. With the phase-3
// trials given (the tuned PID alone on x_d, PID1 and the tuned PID on the steps), their
// comparison too.
struct Phase3 {
  const roles::TrialData* tuned_on_reference = nullptr;
  double pid1_e_rms_um = 0.0;  // trial 1: PID1 alone on x_d
  double tuned_e_rms_um = 0.0;
  std::vector<learning::StepResponseMetrics> pid1_steps, tuned_steps;
  double learner_e_rms_um = -1.0;    // the last learning trial (ilc_trials); < 0: not known
  double nonlinear_e_rms_um = -1.0;  // the nonlinear equivalent alone on x_d; < 0: not run yet
};
std::string write_tuning(const std::string& dir, const PidTuning& t, const Phase3* phase3 = nullptr);

}  // namespace iterum::supervisor
