#include "supervisor/convergence.hpp"

#include "supervisor/learning_law.hpp"
#include "supervisor/results.hpp"

#include <cmath>
#include <complex>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "learning/lifted_model.hpp"
#include "learning/pid_controller.hpp"
#include "core/plants.hpp"
#include "learning/predictive_ilc.hpp"
#include "learning/repetitive_control.hpp"
#include "plant/lti_plant.hpp"

namespace iterum::supervisor {

void classify(ConvergenceReport& r, double rho, const FrequencyCondition& fc, int trials) {
  r.monotonic_factor = fc.sup;
  if (!(rho < 1.0)) {
    r.verdict = Verdict::kDivergent;
  } else if (fc.sup < 1.0) {
    r.verdict = Verdict::kMonotonic;
  } else {
    r.verdict = Verdict::kAsymptotic;
    r.worst_growth = std::pow(fc.sup, std::max(0, trials - 1));
    r.growth_band_low_rad_s = fc.band_low_rad_s;
    r.growth_band_high_rad_s = fc.band_high_rad_s;
    r.worst_w_rad_s = fc.sup_w_rad_s;
    char buf[240];
    std::snprintf(buf, sizeof buf, "not monotonic: the error near %.0f rad/s grows by %.4f per trial (%.0f-%.0f rad/s above 1); "
                  "it converges asymptotically, but over %d trials it may grow by up to %.3g",
                  fc.sup_w_rad_s, fc.sup, fc.band_low_rad_s, fc.band_high_rad_s, trials, r.worst_growth);
    r.warnings.push_back(buf);
  }
  r.converges = r.verdict != Verdict::kDivergent;
}

namespace {

// Chapter 5: Theorem 5.1's lifted figure |1 - γ CG| (5.4) with the shift applied, and the
// per-two-cycle factor of a harmonic ω of the reference, |1 - γ e^{jω(T-N̄+1)h} P(e^{jωh})|,
// which decides whether that harmonic of the error shrinks ((5.13) in the frequency domain).
ConvergenceReport repetitive(const config::ExperimentConfig& cfg) {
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
  for (int k = 1; k <= period / 2; ++k) r.curve.push_back({k * w0, factor(k * w0), factor(k * w0)});
  r.monotonic_factor = worst;  // per two periods
  r.verdict = !r.converges ? Verdict::kDivergent : worst < 1.0 ? Verdict::kMonotonic : Verdict::kAsymptotic;
  if (r.verdict == Verdict::kAsymptotic) {
    r.worst_growth = std::pow(worst, std::max(0, cfg.trials - 1) / 2.0);
    r.growth_band_low_rad_s = r.growth_band_high_rad_s = r.worst_w_rad_s = worst_w;
    for (const auto& p : r.curve) {
      if (p.factor < 1.0) continue;
      if (p.w_rad_s < r.growth_band_low_rad_s) r.growth_band_low_rad_s = p.w_rad_s;
      if (p.w_rad_s > r.growth_band_high_rad_s) r.growth_band_high_rad_s = p.w_rad_s;
    }
  }
  if (worst >= 1.0 && r.converges) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the harmonic at %.2f rad/s grows by %.3f every two periods: without a filter a long run diverges",
                  worst_w, worst);
    r.warnings.push_back(buf);
  }
  return r;
}

// The lifted map u(0..N-1) -> y(r..r+N-1) of an LTI plant (delay as states), r its
// relative degree.
learning::LiftedModel lifted_of(const config::LtiConfig& lti, const config::ExperimentConfig& cfg, int* r,
                                double* first_markov = nullptr) {
  plant::LtiPlantOptions o;
  o.input_delay_s = lti.input_delay_s;
  const plant::LtiPlant p(lti.model, cfg.sample_time_s, o);
  const plant::StateSpace d = p.delay_free_realisation();
  Eigen::VectorXd g(cfg.samples_per_trial());
  p.markov_parameters(g);
  const int rel = learning::relative_degree_of(g);
  if (r) *r = rel;
  if (first_markov) *first_markov = rel < g.size() ? g[rel] : 0.0;
  learning::LiftedModelOptions lo;
  lo.relative_degree = rel;
  return learning::LiftedModel::time_invariant(d.A, Eigen::MatrixXd(d.B), Eigen::MatrixXd(d.C),
                                               Eigen::MatrixXd::Constant(1, 1, d.D), cfg.samples_per_trial() - rel, lo);
}

// Chapter 6: Theorem 6.1's closed-loop matrix E (6.24) on the nominal model, E = I - G L
// with the true plant, and Theorem 6.2's admissible model error phi.
ConvergenceReport predictive(const config::ExperimentConfig& cfg) {
  ConvergenceReport r;
  r.applies = true;
  const auto& pr = cfg.learning.predictive;
  if (cfg.samples_per_trial() > 2001) {
    r.warnings.push_back("trial longer than 2000 samples: the dense lifted check is skipped");
    return r;
  }
  const auto nominal = lifted_of(pr.nominal, cfg, nullptr);
  const auto truth = lifted_of(cfg.plant.lti, cfg, nullptr);
  const learning::PredictiveIlc law(nominal, pr.horizon, pr.gamma);
  const double rho_nominal = learning::spectral_radius(learning::closed_loop_matrix(nominal.G(), pr.horizon, pr.gamma));
  const double rho_true = learning::spectral_radius(learning::closed_loop_matrix(truth.G(), law));
  r.figures.push_back({"theorem 6.1 spectral radius of E (nominal)", rho_nominal, "(6.24) on the design model; < 1"});
  r.figures.push_back({"spectral radius of I - G_plant L", rho_true, "the loop the run will have; < 1 required"});
  const auto bound = learning::theorem_6_2_bound(nominal.G(), pr.horizon, pr.gamma, learning::MatrixNorm::kSpectral);
  const double model_error = learning::matrix_norm(truth.G() - nominal.G(), learning::MatrixNorm::kSpectral);
  r.figures.push_back({"||G_plant - G_nominal|| (spectral)", model_error, "the model error"});
  r.figures.push_back({"theorem 6.2 admissible phi (spectral, with b)", bound.phi_upper_with_b,
                       "sufficient: model error below it certifies convergence"});
  const Eigen::MatrixXd E = learning::closed_loop_matrix(truth.G(), law);
  const double norm = learning::matrix_norm(E, learning::MatrixNorm::kSpectral);
  r.figures.push_back({"||I - G_plant L|| (spectral)", norm, "< 1: monotonic convergence"});
  r.monotonic_factor = norm;
  r.converges = rho_true < 1.0;
  r.verdict = !r.converges ? Verdict::kDivergent : norm < 1.0 ? Verdict::kMonotonic : Verdict::kAsymptotic;
  if (r.verdict == Verdict::kAsymptotic) {
    // The exact worst growth max_k ||E^k|| over the run where it is cheap, else the bound ||E||^k.
    if (E.rows() <= 400) {
      Eigen::MatrixXd power = E;
      for (int k = 1; k < cfg.trials; ++k) {
        r.worst_growth = std::max(r.worst_growth, learning::matrix_norm(power, learning::MatrixNorm::kSpectral));
        power = power * E;
      }
    } else {
      r.worst_growth = std::pow(norm, std::max(0, cfg.trials - 1));
    }
  }
  if (model_error >= bound.phi_upper_with_b && r.converges) {
    r.warnings.push_back("the model error exceeds theorem 6.2's bound: not certified, though E's spectrum converges");
  }
  return r;
}

// Theorem 3.1's sufficient condition for the PMLM loop (3.14): the norm of
// [[1 - C1 θ, -C1 θ k_d], [-C2 θ, 1 - C2 θ k_d]], θ = ∫_0^T e^{A(T-τ)} dτ B K, in SI units.
void theorem_3_1(const config::ExperimentConfig& cfg, ConvergenceReport& r) {
  const auto& p = cfg.plant.pmlm;
  const double k1 = p.force_constant_N_per_A * p.back_emf_V_s_per_m / p.resistance_ohm;  // K_1
  const double k2 = p.force_constant_N_per_A / p.resistance_ohm;                         // K_2
  const double kp = cfg.controller.gains.kp_V_per_um * 1e6, kd = cfg.controller.gains.kd_V_s_per_um * 1e6;
  if (!(kp > 0)) return;
  Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
  aug(0, 1) = 1.0;
  aug(1, 0) = -k2 * kp / p.mass_kg;
  aug(1, 1) = -(k1 / p.mass_kg + k2 * kd / p.mass_kg);
  aug(1, 2) = k2 * kp / p.mass_kg;  // B
  const Eigen::Matrix3d e = (aug * cfg.sample_time_s).exp();
  const Eigen::Vector2d theta = e.block<2, 1>(0, 2) * cfg.learning.gain;  // ∫ e^{Aτ} dτ B K
  const double kd_over_kp = kd / kp;
  Eigen::Matrix2d m;
  m << 1 - theta[0], -theta[0] * kd_over_kp, -theta[1], 1 - theta[1] * kd_over_kp;
  const double norm = m.operatorNorm();
  r.figures.push_back({"theorem 3.1 matrix norm (2-norm)", norm, "sufficient for (3.16) on (3.14); < 1 certifies"});
  if (norm >= 1.0) {
    r.warnings.push_back("theorem 3.1's sufficient condition does not hold (its velocity row weighs C2 θ, "
                         "large at this gain): convergence rests on the lifted spectral radius");
  }
}

void classify_p_type(ConvergenceReport& r, const Eigen::VectorXd& g, double rho, const config::ExperimentConfig& cfg) {
  const double h = cfg.sample_time_s, k = cfg.learning.gain;
  const int lead = cfg.learning.shift_steps;
  classify_learning(r, g, rho, cfg, [=](double w) { return k * std::polar(1.0, w * h * lead); }, {}, 2);
  r.figures.push_back({"sup |1 - K e^{jw shift h} G|", r.monotonic_factor, "< 1: monotonic convergence on long trials"});
  if (r.verdict != Verdict::kMonotonic) {
    if (const double kmax = largest_monotonic_gain(g, h, lead); kmax > 0.0) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "monotonic with gain below %.4g (e.g. %.3g)%s", kmax, 0.8 * kmax,
                    r.suggestion.empty() ? "" : "; or ");
      r.suggestion = buf + r.suggestion;
    }
  }
}

// P-type ILC on the reference of a motor's feedback loop (chapters 3, 4): the loop's linear
// part (friction, ripple and any RBF left out), its response g to a unit reference offset
// (the lifted map is lower-triangular Toeplitz in g), |1 - K g[shift]| (spectral radius) and
// the long-trial monotonic factor sup_w |1 - K e^{j w shift h} G(e^{j w h})|.
ConvergenceReport check_p_type_reference(const config::ExperimentConfig& cfg) {
  Eigen::VectorXd g;
  ConvergenceReport r = report_on_learned_response(cfg, g);
  if (!r.applies) return r;
  const int shift = cfg.learning.shift_steps;
  const double peak = g.cwiseAbs().maxCoeff();
  int first = 0;
  while (first < g.size() && std::abs(g[first]) <= 1e-12 * peak) ++first;
  if (first != shift) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "shift_steps = %d but the loop's first response is %d samples after the offset", shift,
                  first);
    r.warnings.push_back(buf);
  }
  const double rho = std::abs(1.0 - cfg.learning.gain * (shift < g.size() ? g[shift] : 0.0));
  r.figures.push_back({"spectral radius |1 - K g[shift]|", rho, "lifted error map of (3.8) on the linear loop; < 1 required"});
  classify_p_type(r, g, rho, cfg);
  if (cfg.learning.has_rbf()) r.warnings.push_back("the online RBF is left out of the check (time-varying)");
  if (cfg.plant.type == config::PlantType::kPmlm) theorem_3_1(cfg, r);
  return r;
}

// P-type ILC on the input of an LTI plant: the lifted error map I - K G (shift aligned);
// lower triangular, so its spectral radius is |1 - K g_r|; its 2-norm < 1 is monotonic.
ConvergenceReport p_type(const config::ExperimentConfig& cfg) {
  ConvergenceReport r;
  r.applies = true;
  if (cfg.learning.target == config::LearningTarget::kReference && cfg.controller.feedback) {
    return check_p_type_reference(cfg);
  }
  if (cfg.plant.type != config::PlantType::kLti || cfg.controller.feedback) {
    r.applies = false;  // the input of a motor's feedback loop: not checked yet
    return r;
  }
  int rel = 0;
  double g_r = 0.0;
  const auto lifted = lifted_of(cfg.plant.lti, cfg, &rel, &g_r);
  if (cfg.learning.shift_steps != rel) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "shift_steps = %d but the plant's relative degree is %d: the law reads the wrong sample",
                  cfg.learning.shift_steps, rel);
    r.warnings.push_back(buf);
  }
  const double rho = std::abs(1.0 - cfg.learning.gain * g_r);
  r.figures.push_back({"spectral radius |1 - K g_r|", rho, "lifted error map; < 1 required"});
  if (cfg.samples_per_trial() <= 2001) {
    const Eigen::MatrixXd E = Eigen::MatrixXd::Identity(lifted.G().rows(), lifted.G().cols()) - cfg.learning.gain * lifted.G();
    r.figures.push_back({"||I - K G|| (spectral)", learning::matrix_norm(E, learning::MatrixNorm::kSpectral),
                         "< 1: monotonic convergence"});
  }
  Eigen::VectorXd g;  // the Markov parameters: the lifted map's Toeplitz symbol
  learned_response(cfg, g);
  classify_p_type(r, g, rho, cfg);
  if (cfg.learning.shift_steps != rel) {
    r.verdict = Verdict::kDivergent;  // the law reads the wrong sample: (3.8)'s map is not the one above
  }
  r.converges = r.verdict != Verdict::kDivergent;
  return r;
}

}  // namespace

bool learned_response(const config::ExperimentConfig& cfg, Eigen::VectorXd& g) {
  const double h = cfg.sample_time_s;
  const int n = cfg.samples_per_trial();
  if (cfg.learning.target == config::LearningTarget::kReference && cfg.controller.feedback) {
    // The loop's linear part (core/plants.hpp); none for an LTI plant (checked lifted).
    const std::unique_ptr<plant::Plant> p = plants::make_plant(cfg)->linear_part();
    if (!p) return false;
    Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
    learning::PidController pid(cfg.controller.gains, h);
    const double offset_m = 1e-6;  // a unit (um) impulse: linear, so its size does not matter
    // At sample 1, not 0: the PID's first sample has no derivative, so the map is Toeplitz
    // (shift-invariant) only from sample 1 on.
    const int at = 1;
    for (int k = 0; k < n; ++k) {
      y[k] = p->output();
      p->step(pid.update(k == at ? offset_m : 0.0, y[k]).voltage_V);
    }
    g = y.tail(n - at) / offset_m;
    return true;
  }
  if (cfg.plant.type != config::PlantType::kLti || cfg.controller.feedback) return false;
  g.resize(n);
  plant::LtiPlantOptions o;
  o.input_delay_s = cfg.plant.lti.input_delay_s;
  plant::LtiPlant(cfg.plant.lti.model, h, o).markov_parameters(g);
  return true;
}

ConvergenceReport report_on_learned_response(const config::ExperimentConfig& cfg, Eigen::VectorXd& g) {
  ConvergenceReport r;
  r.applies = learned_response(cfg, g);
  return r;
}

void classify_learning(ConvergenceReport& r, const Eigen::VectorXd& g, double rho, const config::ExperimentConfig& cfg,
                       const Response& l, const Gain& q, int q_order) {
  const double h = cfg.sample_time_s;
  const FrequencyCondition fc = frequency_condition(g, h, l, q);
  r.curve = fc.curve;
  classify(r, rho, fc, cfg.trials);
  if (r.verdict != Verdict::kMonotonic) {
    if (const double cutoff = largest_monotonic_q_cutoff_hz(g, h, l, q_order); cutoff > 0.0) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "monotonic with an order-%d zero-phase Q-filter of cutoff below %.4g Hz "
                    "(law: filtered_ilc, filtered.q_filter) and this L", q_order, cutoff);
      r.suggestion = buf;
    }
  }
}

ConvergenceReport check_repetitive(const config::ExperimentConfig& cfg) { return repetitive(cfg); }
ConvergenceReport check_predictive(const config::ExperimentConfig& cfg) { return predictive(cfg); }
ConvergenceReport check_p_type(const config::ExperimentConfig& cfg) { return p_type(cfg); }

ConvergenceReport check_convergence(const config::ExperimentConfig& cfg) { return law_convergence(cfg); }

void write_convergence_condition(const std::string& dir, const ConvergenceReport& r) {
  if (r.curve.empty()) return;
  bool filtered = false;
  for (const auto& p : r.curve) filtered = filtered || p.unfiltered != p.factor;
  std::string csv = filtered ? "w_rad_s,factor,unfiltered\n" : "w_rad_s,factor\n";
  char line[96];
  for (const auto& p : r.curve) {
    if (filtered) {
      std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g\n", p.w_rad_s, p.factor, p.unfiltered);
    } else {
      std::snprintf(line, sizeof line, "%.9g,%.9g\n", p.w_rad_s, p.factor);
    }
    csv += line;
  }
  write_file_atomically(dir + "/convergence_condition.csv", csv);
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::kMonotonic: return "monotonic";
    case Verdict::kAsymptotic: return "asymptotic only";
    case Verdict::kDivergent: return "divergent";
    case Verdict::kNone: break;
  }
  return "none";
}

std::string refusal(const ConvergenceReport& r, const config::ExperimentConfig& cfg) {
  const std::string hint = r.suggestion.empty() ? "" : " (" + r.suggestion + ")";
  char buf[400];
  switch (r.verdict) {
    case Verdict::kNone:
    case Verdict::kMonotonic: return "";
    case Verdict::kDivergent: return "the learning law diverges: its lifted error map's spectral radius is 1 or more" + hint;
    case Verdict::kAsymptotic:
      if (!cfg.learning.accept_asymptotic) {
        std::snprintf(buf, sizeof buf, "the learning law converges only asymptotically: over %d trials the error may grow "
                      "by up to %.3g first (%.0f-%.0f rad/s); learning.accept: asymptotic runs it if that stays within "
                      "the learning guard's bound (%g)", cfg.trials, r.worst_growth, r.growth_band_low_rad_s,
                      r.growth_band_high_rad_s, cfg.learning.guard.max_error_growth);
        return buf + hint;
      }
      if (!(r.worst_growth <= cfg.learning.guard.max_error_growth)) {
        std::snprintf(buf, sizeof buf, "the learning law converges only asymptotically and over %d trials the error may "
                      "grow by up to %.3g (%.4g per trial near %.0f rad/s), beyond the learning guard's bound %g, "
                      "although learning.accept is asymptotic", cfg.trials, r.worst_growth, r.monotonic_factor,
                      r.worst_w_rad_s, cfg.learning.guard.max_error_growth);
        return buf + hint;
      }
      return "";
  }
  return "";
}

}  // namespace iterum::supervisor
