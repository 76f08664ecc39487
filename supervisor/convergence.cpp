#include "supervisor/convergence.hpp"

#include <cmath>
#include <complex>

#include "learning/repetitive_control.hpp"
#include "plant/lti_plant.hpp"

namespace iterum::supervisor {
namespace {

// Chapter 5: Theorem 5.1's lifted figure |1 - γ CG| (5.4) with the shift applied, and the
// per-two-cycle factor of a harmonic ω of the reference, |1 - γ e^{jω(T-N̄+1)h} P(e^{jωh})|,
// which decides whether that harmonic of the error shrinks ((5.13) in the frequency domain).
ConvergenceReport check_repetitive(const config::ExperimentConfig& cfg) {
  ConvergenceReport r;
  r.applies = true;
  if (cfg.plant.type != config::PlantType::kLti) {
    r.warnings.push_back("repetitive control is checked on LTI plants only");
    return r;
  }
  const auto& rc = cfg.learning.rc;
  const double h = cfg.sample_time_s;
  const int period = cfg.samples_per_trial() - 1;
  const int assumed = static_cast<int>(std::lround(rc.assumed_delay_s / h));
  const int shift = rc.usual ? 0 : period - assumed;
  plant::LtiPlantOptions o;
  o.input_delay_s = cfg.plant.lti.input_delay_s;
  const plant::LtiPlant p(cfg.plant.lti.model, h, o);
  Eigen::VectorXd g(8 * period + 8);
  p.markov_parameters(g);
  const double theorem = learning::theorem_5_1_factor(rc.gain, g, period, shift);
  r.figures.push_back({"theorem 5.1 |1 - gamma CG|", theorem,
                       "lifted figure (5.4); the roots of (5.14) have modulus sqrt of it; < 1 required"});
  auto factor = [&](double w) {
    std::complex<double> pz = 0.0;
    for (Eigen::Index j = 0; j < g.size(); ++j) pz += g[j] * std::polar(1.0, -w * h * static_cast<double>(j));
    return std::abs(1.0 - rc.gain * std::polar(1.0, w * h * (period - shift + 1)) * pz);
  };
  const double w0 = 2 * 3.14159265358979323846 / (period * h);
  const double fundamental = factor(w0);
  r.figures.push_back({"two-cycle factor at the reference's fundamental", fundamental,
                       "how the error at the reference frequency changes every two periods; < 1 required"});
  double worst = 0.0, worst_w = 0.0;
  for (int k = 1; k <= period / 2; ++k) {
    const double f = factor(k * w0);
    if (f > worst) {
      worst = f;
      worst_w = k * w0;
    }
  }
  r.figures.push_back({"worst two-cycle factor over all harmonics", worst, "above 1: a long run grows there"});
  r.converges = theorem < 1.0 && fundamental < 1.0;
  if (worst >= 1.0 && r.converges) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the harmonic at %.2f rad/s grows by %.3f every two periods: without a filter a long run diverges",
                  worst_w, worst);
    r.warnings.push_back(buf);
  }
  return r;
}

}  // namespace

ConvergenceReport check_convergence(const config::ExperimentConfig& cfg) {
  if (cfg.learning.law == config::LearningLaw::kRepetitiveControl) return check_repetitive(cfg);
  return {};
}

}  // namespace iterum::supervisor
