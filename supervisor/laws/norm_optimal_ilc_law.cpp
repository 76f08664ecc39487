// Norm-optimal ILC (learning/norm_optimal_ilc.hpp) through the LearningLaw interface, on the
// learned feedforward of an LTI plant, with the lifted window of the gradient and predictive
// ILC (u(0..N-1) -> y(r..r+N-1)); and its check.
#include <cmath>
#include <optional>

#include "learning/norm_optimal_ilc.hpp"
#include "plant/lti_plant.hpp"
#include "supervisor/laws/laws.hpp"

namespace iterum::supervisor::laws {
namespace {

bool on_reference(const config::ExperimentConfig& cfg) {
  return cfg.learning.target == config::LearningTarget::kReference;
}

NominalLti nominal_of(const config::ExperimentConfig& cfg) {
  if (on_reference(cfg)) return loop_nominal(cfg, "norm-optimal ILC");
  return nominal_lti(cfg.learning.norm_optimal.nominal, cfg, "norm-optimal ILC");
}

class NormOptimalIlcLaw final : public LearningLaw {
 public:
  explicit NormOptimalIlcLaw(const config::ExperimentConfig& cfg) {
    const NominalLti n = nominal_of(cfg);
    const auto& no = cfg.learning.norm_optimal;
    window_ = {n.relative_degree, on_reference(cfg)};
    ilc_.emplace(n.d.A, Eigen::VectorXd(n.d.B), Eigen::RowVectorXd(n.d.C), n.relative_degree, no.q_weight, no.r_weight,
                 no.s_weight, cfg.samples_per_trial() - n.relative_degree);
  }

  Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) override {
    return window_.update(in, next, why, [&](const auto& u, const auto& e, auto& u_next) { return ilc_->update(u, e, u_next); });
  }

 private:
  LiftedWindow window_;
  std::optional<learning::NormOptimalIlc> ilc_;
};

}  // namespace

std::unique_ptr<LearningLaw> make_norm_optimal_ilc(const config::ExperimentConfig& cfg) {
  return std::make_unique<NormOptimalIlcLaw>(cfg);
}

// On long trials (symbols of the lifted Toeplitz maps) the law is u_{i+1} = Q (u_i + L e_i) with
//   L = q conj(G_n) / (q |G_n|^2 + r),   Q = (q |G_n|^2 + r) / (q |G_n|^2 + r + s),
// G_n the nominal model: (q|G_n|^2 + r + s) du = q conj(G_n) e - s u. Against the plant G its
// error (s = 0) or its input's distance to the fixed point (s > 0) is multiplied per trial by
// |Q (1 - L G)|; with the exact model that is r / (q |G|^2 + r + s) < 1 for every r > 0:
// monotonic. With the exact model the lifted map is symmetric (spectral radius =
// 2-norm <= sup); otherwise sup >= 1 is counted divergent, as for the gradient ILC.
ConvergenceReport check_norm_optimal_ilc(const config::ExperimentConfig& cfg) {
  Eigen::VectorXd g;
  ConvergenceReport r = report_on_learned_response(cfg, g);
  if (!r.applies) return r;
  const NominalLti n = nominal_of(cfg);
  const auto& no = cfg.learning.norm_optimal;
  const double h = cfg.sample_time_s, q = no.q_weight, rw = no.r_weight, s = no.s_weight;
  const Response l = [&](double w) {
    const std::complex<double> gn = impulse_response_symbol(n.g, h, w);
    return q * std::conj(gn) / (q * std::norm(gn) + rw);
  };
  Gain qf;  // s = 0: Q = 1
  if (s > 0.0) {
    qf = [&](double w) {
      const double g2 = q * std::norm(impulse_response_symbol(n.g, h, w));
      return (g2 + rw) / (g2 + rw + s);
    };
  }
  const FrequencyCondition fc = frequency_condition(g, h, l, qf);
  classify_learning(r, g, fc.sup, cfg, l, qf, 2);
  r.figures.push_back({s > 0.0 ? "sup |Q (1 - L G)|, L = q conj(G_nominal) / (q |G_nominal|^2 + r), "
                                 "Q = (q |G_nominal|^2 + r) / (q |G_nominal|^2 + r + s)"
                               : "sup |1 - q G conj(G_nominal) / (q |G_nominal|^2 + r)|",
                       r.monotonic_factor, "< 1: monotonic convergence (exact model: r / (q |G|^2 + r + s))"});
  if (s > 0.0) r.warnings.push_back("s_weight > 0: the error converges to a biased fixed point, not to zero");
  // (a Butterworth Q-filter cutoff is no remedy here)
  r.suggestion = r.verdict != Verdict::kMonotonic
                     ? "a larger r_weight (smaller steps), or a nominal model whose phase is within 90 degrees of the "
                       "plant's wherever |G| is not negligible"
                     : "";
  return r;
}

}  // namespace iterum::supervisor::laws
