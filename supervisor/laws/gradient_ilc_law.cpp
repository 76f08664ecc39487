// Gradient ILC u_{i+1} = u_i + beta G^T e_i (learning/gradient_ilc.hpp) through the
// LearningLaw interface, with the lifted window of the predictive ILC (u(0..N-1) ->
// y(r..r+N-1)); and its check. Two maps G: the learned feedforward of an LTI plant (its
// nominal model, G^T by the adjoint), or the reference offset of a feedback loop (the loop's
// linear part under its PID, learned_response: the exact G, G^T by correlation).
#include <cmath>
#include <optional>

#include "learning/gradient_ilc.hpp"
#include "learning/lifted_model.hpp"
#include "plant/lti_plant.hpp"
#include "supervisor/convergence.hpp"
#include "supervisor/laws/laws.hpp"

namespace iterum::supervisor::laws {
namespace {

bool on_reference(const config::ExperimentConfig& cfg) {
  return cfg.learning.target == config::LearningTarget::kReference;
}

// The Markov parameters and relative degree of the map G the law descends on.
NominalLti nominal_of(const config::ExperimentConfig& cfg) {
  if (!on_reference(cfg)) return nominal_lti(cfg.learning.gradient.nominal, cfg, "gradient ILC");
  return loop_nominal(cfg, "gradient ILC");
}

class GradientIlcLaw final : public LearningLaw {
 public:
  explicit GradientIlcLaw(const config::ExperimentConfig& cfg) {
    const NominalLti n = nominal_of(cfg);
    window_ = {n.relative_degree, on_reference(cfg)};
    // G^T e by the adjoint pass, O(N n^2): on a loop, of its realised linear part.
    ilc_.emplace(n.d.A, Eigen::VectorXd(n.d.B), Eigen::RowVectorXd(n.d.C), n.relative_degree,
                 cfg.learning.gradient.beta, cfg.samples_per_trial() - n.relative_degree);
  }

  Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) override {
    return window_.update(in, next, why, [&](const auto& u, const auto& e, auto& u_next) { return ilc_->update(u, e, u_next); });
  }

 private:
  LiftedWindow window_;
  std::optional<learning::GradientIlc> ilc_;
};

}  // namespace

std::unique_ptr<LearningLaw> make_gradient_ilc(const config::ExperimentConfig& cfg) {
  return std::make_unique<GradientIlcLaw>(cfg);
}

// The error map I - beta G_plant G_nominal^T: its symbol 1 - beta G_plant conj(G_nominal)
// against frequency. With the exact model it is symmetric, its spectral radius is its norm,
// and the finite window's singular values lie below sup |G|: sup < 1 is monotonic; above 1
// it is counted divergent (no triangular structure gives a smaller spectral radius).
ConvergenceReport check_gradient_ilc(const config::ExperimentConfig& cfg) {
  Eigen::VectorXd g;
  ConvergenceReport r = report_on_learned_response(cfg, g);
  if (!r.applies) return r;
  const NominalLti n = nominal_of(cfg);
  const double h = cfg.sample_time_s, beta = cfg.learning.gradient.beta;
  const Response l = [&](double w) { return beta * std::conj(impulse_response_symbol(n.g, h, w)); };
  const FrequencyCondition fc = frequency_condition(g, h, l, {});
  classify_learning(r, g, fc.sup, cfg, l, {}, 2);
  r.figures.push_back({"sup |1 - beta G conj(G_nominal)|", r.monotonic_factor, "< 1: monotonic convergence"});
  double peak = 0.0;
  for (const auto& p : fc.curve) peak = std::max(peak, std::abs(impulse_response_symbol(n.g, h, p.w_rad_s)));
  if (peak > 0.0) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "monotonic with beta below %.4g (2 / sup|G|^2 of the nominal model)", 2.0 / (peak * peak));
    r.suggestion = r.verdict != Verdict::kMonotonic ? buf : "";  // (a Q-filter cutoff is no remedy here)
  }
  return r;
}

}  // namespace iterum::supervisor::laws
