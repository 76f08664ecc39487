// The thesis' convergence conditions, evaluated on the discretised model a run will use,
// before it runs (iterum check, and iterum run unless --allow-divergent).
#pragma once

#include <string>
#include <vector>

#include "core/config.hpp"
#include "supervisor/frequency_condition.hpp"

namespace iterum::supervisor {

struct ConvergenceFigure {
  std::string name;   // what was computed
  double value = 0.0;
  std::string meaning;
};

// What a user can wait for (issue "verdicts that mean what they say"):
//  - monotonic: the trial-to-trial error map contracts in the 2-norm (every trial is no
//    worse than the one before, by the margin 1 - factor);
//  - asymptotic: the spectral radius is below 1, so the error converges in the end, but
//    it can grow first: by up to worst_growth over the run's trials, in [band_low, band_high];
//  - divergent: the spectral radius is 1 or more.
enum class Verdict { kNone, kMonotonic, kAsymptotic, kDivergent };
const char* verdict_name(Verdict v);  // "monotonic", "asymptotic only", "divergent", "none"

struct ConvergenceReport {
  bool applies = false;   // false: no condition for this learning law (yet)
  bool converges = true;  // not divergent (the error converges in the end)
  Verdict verdict = Verdict::kNone;
  double monotonic_factor = 0.0;  // the contraction per trial (2-norm), < 1: monotonic
  double worst_growth = 1.0;      // bound on ||e_k|| / ||e_1|| over the run's trials (1: never grows)
  double growth_band_low_rad_s = 0.0, growth_band_high_rad_s = 0.0;
  double worst_w_rad_s = 0.0;  // where the factor peaks
  std::string suggestion;  // settings that would be monotonic, when it is not
  std::vector<FrequencyPoint> curve;  // |Q (1 - L G)| against frequency, where the law has one
  std::vector<ConvergenceFigure> figures;
  std::vector<std::string> warnings;
};

// Why the config must not run as it is ("" : it may): divergent; or asymptotic only
// unless learning.accept is asymptotic and the predicted growth stays within the learning
// guard's bound. --allow-divergent overrides it (the caller's decision).
std::string refusal(const ConvergenceReport& r, const config::ExperimentConfig& cfg);

// The configured law's condition (its registry entry, supervisor/learning_law.hpp).
ConvergenceReport check_convergence(const config::ExperimentConfig& cfg);

// The thesis' conditions, one per law family: (3.8)'s lifted and frequency figures on the
// motor loop or an LTI plant, Theorem 5.1 for repetitive control, Theorems 6.1/6.2.
ConvergenceReport check_p_type(const config::ExperimentConfig& cfg);
ConvergenceReport check_repetitive(const config::ExperimentConfig& cfg);
ConvergenceReport check_predictive(const config::ExperimentConfig& cfg);

// Writes dir/convergence_condition.csv (w_rad_s,factor[,unfiltered]) from r's curve, for
// the report's plot and iterum check --plot; nothing when r has no curve. Throws
// std::runtime_error when it cannot write.
void write_convergence_condition(const std::string& dir, const ConvergenceReport& r);

// Building blocks of a law's check. The impulse response g of what the law learns through
// (g[j]: the output j samples after a unit change at sample 0): a motor loop's linear part
// under its PID from a reference offset, or an LTI plant's Markov parameters from its input.
// false when the config has neither (no linear map to check).
bool learned_response(const config::ExperimentConfig& cfg, Eigen::VectorXd& g);
// A report that applies with g filled by learned_response, or one that does not apply.
ConvergenceReport report_on_learned_response(const config::ExperimentConfig& cfg, Eigen::VectorXd& g);
// Monotonic, asymptotic only or divergent from the lifted spectral radius rho and the
// frequency condition fc (the worst growth over the run bounded by sup f^(trials - 1)).
void classify(ConvergenceReport& r, double rho, const FrequencyCondition& fc, int trials);
// Two synchronised axes (ExperimentConfig::synchronised: a gantry, or cross-coupled ILC):
// the coupled loops' 2x2 map and the laws on both axes with the coupling, as one MIMO
// condition (supervisor/mimo_convergence.cpp).
ConvergenceReport check_synchronised(const config::ExperimentConfig& cfg);
// Fills verdict, factor, growth, band, curve and (not monotonic) a Q-filter cutoff
// suggestion from the lifted spectral radius rho and u_{i+1} = Q (u_i + L e_i) on g.
void classify_learning(ConvergenceReport& r, const Eigen::VectorXd& g, double rho, const config::ExperimentConfig& cfg,
                       const Response& l, const Gain& q, int q_order);

}  // namespace iterum::supervisor
