// The filtered ILC u_{i+1} = Q (u_i + L e_i) (learning/filtered_ilc.hpp) through the
// LearningLaw interface, on the reference offset or on the learned feedforward, and its
// convergence check: the frequency condition sup |Q (1 - L G)| < 1 on the loop's linear
// part or the LTI plant (Bristow, Tharayil and Alleyne 2006).
#include <cmath>

#include "learning/filtered_ilc.hpp"
#include "supervisor/laws/laws.hpp"

namespace iterum::supervisor::laws {
namespace {

learning::FilteredIlc make_filter(const config::ExperimentConfig& cfg) {
  const auto& f = cfg.learning.filtered;
  if (f.model_inverse) {  // the nominal model's inverse (ZPETC), on the lifted window's shift r
    const NominalLti n = nominal_lti(f.nominal, cfg, "filtered ILC");
    const learning::ModelInverseFilter inverse(n.d.A, Eigen::VectorXd(n.d.B), Eigen::RowVectorXd(n.d.C),
                                               n.relative_degree);
    return learning::FilteredIlc(inverse, f.gamma_p, {f.q_order, f.q_cutoff_hz}, cfg.sample_time_s);
  }
  return learning::FilteredIlc({f.gamma_p, f.gamma_d, f.lead}, {f.q_order, f.q_cutoff_hz}, cfg.sample_time_s);
}

class FilteredIlcLaw final : public LearningLaw {
 public:
  explicit FilteredIlcLaw(const config::ExperimentConfig& cfg)
      : ilc_(make_filter(cfg)), on_reference_(cfg.learning.target == config::LearningTarget::kReference) {}

  Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) override {
    const Eigen::Index n = in.data.samples();
    Eigen::VectorXd& out = on_reference_ ? next.reference_offset_m : next.feedforward_V;
    out.resize(n);
    const auto status =
        ilc_.update(on_reference_ ? in.data.reference_offset_m : in.applied_feedforward, in.data.error_m(), out);
    return outcome(status, why);
  }

 private:
  learning::FilteredIlc ilc_;
  bool on_reference_;
};

}  // namespace

std::unique_ptr<LearningLaw> make_filtered_ilc(const config::ExperimentConfig& cfg) {
  return std::make_unique<FilteredIlcLaw>(cfg);
}

// The lifted map without Q is lower triangular (lead at most the relative degree), its
// diagonal 1 - (gamma_p + gamma_d) g[lead] + gamma_d g[lead - 1]: that is the spectral
// radius the asymptotic verdict rests on. Q (not causal) is judged in frequency only. The
// model inverse of a minimum-phase model is lower triangular on the window too (shift r),
// diagonal 1 - gamma g[r] / B_s[0]; ZPETC's anti-causal B_u(z) is not, so there the frequency
// condition's sup stands in for the spectral radius (sup >= 1 is counted divergent).
ConvergenceReport check_filtered_ilc(const config::ExperimentConfig& cfg) {
  Eigen::VectorXd g;
  ConvergenceReport r = report_on_learned_response(cfg, g);
  if (!r.applies) return r;
  const auto& f = cfg.learning.filtered;
  const learning::FilteredIlc law = make_filter(cfg);
  auto at = [&](int j) { return j >= 0 && j < g.size() ? g[j] : 0.0; };
  double rho = std::abs(1.0 - (f.gamma_p + f.gamma_d) * at(f.lead) + f.gamma_d * at(f.lead - 1));
  if (const auto* inverse = law.model_inverse()) {
    const Response l = [&](double w) { return law.l_response(w); };
    rho = inverse->minimum_phase() ? std::abs(1.0 - f.gamma_p * at(inverse->relative_degree()) / inverse->bs()[0])
                                   : frequency_condition(g, cfg.sample_time_s, l, {}).sup;
    if (!inverse->minimum_phase()) {
      r.warnings.push_back("ZPETC: " + std::to_string(inverse->unstable_zeros()) +
                           " zero(s) outside the unit circle left uninverted; L G = |B_u|^2 / B_u(1)^2 with the exact model");
    }
  }
  r.figures.push_back({"spectral radius of the unfiltered lifted map", rho, "|1 - L G| on its diagonal; < 1 required"});
  classify_learning(
      r, g, rho, cfg, [&](double w) { return law.l_response(w); },
      [&](double w) { return law.q_gain(w); }, f.q_order > 0 ? f.q_order : 2);
  r.figures.push_back({"sup |Q (1 - L G)|", r.monotonic_factor, "< 1: monotonic convergence on long trials"});
  if (f.q_order > 0) {
    double unfiltered = 0.0;
    for (const auto& p : r.curve) unfiltered = std::max(unfiltered, p.unfiltered);
    r.figures.push_back({"sup |1 - L G| (without Q)", unfiltered, "what the Q-filter tames"});
    r.warnings.push_back("with a Q-filter the error converges to what Q lets through, not to zero: content above "
                         "the cutoff is not learned");
  }
  if (cfg.learning.target == config::LearningTarget::kReference && cfg.plant.type != config::PlantType::kLti) {
    r.warnings.push_back("the check uses the loop's linear part (friction and ripple left out)");
  }
  return r;
}

}  // namespace iterum::supervisor::laws
