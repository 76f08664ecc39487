// Chapter 4, phase 2: from the last ILC trial, the PID2 that reproduces the ILC's effect
// (4.4)-(4.12), and the final PID = PID1 + PID2 (4.13).
#pragma once

#include <string>

#include "core/config.hpp"
#include "core/roles.hpp"
#include "learning/pid_autotuner.hpp"
#include "learning/step_metrics.hpp"

namespace iterum::supervisor {

struct PidTuning {
  learning::PidTheta pid1;
  learning::PidFitResult fit;
  learning::FinalPid final_pid;
  bool usable() const {
    return fit.status == learning::PidFitStatus::kOk && final_pid.status == learning::FinalPidStatus::kOk;
  }
  // The gains phase 3 validates: the final PID, or PID1 again when the fit is not usable.
  learning::PidTheta validated() const { return usable() ? final_pid.gains : pid1; }
};

// Phase 3's step-setpoint sequence over a trial of n samples.
Eigen::VectorXd step_sequence_m(const config::TuningConfig& t, double sample_time_s, Eigen::Index n);

// Rise, settling, overshoot and errors of each step of a trial on the step sequence.
std::vector<learning::StepResponseMetrics> step_metrics(const config::TuningConfig& t, double sample_time_s,
                                                        const roles::TrialData& trial);

// e = x_d - y (the error to the original reference, µm) and Δu = u - u_ff - PID1[e]: the part
// of the control that the ILC's reference adjustment produced through PID1 (Figure 4.3(a)).
PidTuning tune_pid(const config::ExperimentConfig& cfg, const roles::TrialData& last);

// pid_tuning.json in dir (if not empty); returns the line to print. With the phase-3
// trials given (the tuned PID alone on x_d, PID1 and the tuned PID on the steps), their
// comparison too.
struct Phase3 {
  const roles::TrialData* tuned_on_reference = nullptr;
  double pid1_e_rms_um = 0.0;  // trial 1: PID1 alone on x_d
  double tuned_e_rms_um = 0.0;
  std::vector<learning::StepResponseMetrics> pid1_steps, tuned_steps;
};
std::string write_tuning(const std::string& dir, const PidTuning& t, const Phase3* phase3 = nullptr);

}  // namespace iterum::supervisor
