// Chapter 4, phase 2: from the last ILC trial, the PID2 that reproduces the ILC's effect
// (4.4)-(4.12), and the final PID = PID1 + PID2 (4.13).
#pragma once

#include <string>

#include "components/config.hpp"
#include "components/roles.hpp"
#include "learning/pid_autotuner.hpp"

namespace iterum::supervisor {

struct PidTuning {
  learning::PidTheta pid1;
  learning::PidFitResult fit;
  learning::FinalPid final_pid;
};

// e = x_d - y (the error to the original reference, µm) and Δu = u - u_ff - PID1[e]: the part
// of the control that the ILC's reference adjustment produced through PID1 (Figure 4.3(a)).
PidTuning tune_pid(const config::ExperimentConfig& cfg, const roles::TrialData& last);

// pid_tuning.json in dir (if not empty); returns the line to print.
std::string write_tuning(const std::string& dir, const PidTuning& t);

}  // namespace iterum::supervisor
