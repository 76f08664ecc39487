// Model-free gradient ILC (learning/model_free_ilc.hpp) through the LearningLaw interface,
// on the reference offset or the learned feedforward. Its probes are trials of the run:
// trial 1 + 3k runs a_k (learning), 2 + 3k the mean a_hat (probe_mean), 3 + 3k
// a_hat + alpha T e_k (probe_perturbed); after that one, a_{k+1}. Lockstep only (the config
// refuses realtime): each step needs the trial just finished.
#include <cmath>
#include <cstdio>

#include "learning/model_free_ilc.hpp"
#include "supervisor/laws/laws.hpp"

namespace iterum::supervisor::laws {
namespace {

enum Phase { kLearn = 0, kProbeMean = 1, kProbePerturbed = 2 };
int phase_of(int trial) { return ((trial - 1) % 3 + 3) % 3; }

class ModelFreeIlcLaw final : public LearningLaw {
 public:
  explicit ModelFreeIlcLaw(const config::ExperimentConfig& cfg)
      : ilc_(cfg.learning.model_free.alpha, cfg.learning.model_free.beta, cfg.samples_per_trial()),
        on_reference_(cfg.learning.target == config::LearningTarget::kReference) {
    a_.setZero(ilc_.size());
    e_.setZero(ilc_.size());
    y_mean_.setZero(ilc_.size());
  }

  Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) override {
    const roles::TrialData& d = in.data;
    const Eigen::Index n = ilc_.size();
    if (d.samples() != n) return outcome(learning::UpdateStatus::kSizeMismatch, why);
    const int phase = phase_of(d.trial);
    // A probe's output means something only if the probe ran: the update issued for it.
    if (phase != kLearn && (d.applied_update_trial != d.trial - 1 || learned_from_ != d.trial - 1)) {
      if (why) *why = "model-free ILC: the probe trial did not run the probe issued for it";
      return Outcome::kRejected;
    }
    Eigen::VectorXd& out = on_reference_ ? next.reference_offset_m : next.feedforward_V;
    out.resize(n);
    learning::UpdateStatus status = learning::UpdateStatus::kOk;
    switch (phase) {
      case kLearn:  // a_k as it was applied, e_k; then the mean probe
        a_ = on_reference_ ? d.reference_offset_m : in.applied_feedforward;
        e_ = d.error_m();
        status = ilc_.mean_probe(a_, out);
        break;
      case kProbeMean:  // y(a_hat); then the perturbed probe
        y_mean_ = d.position_m;
        status = ilc_.perturbed_probe(a_, e_, out);
        break;
      default:  // y(a_hat + alpha T e_k): a_{k+1}
        status = ilc_.update(a_, y_mean_, d.position_m, out);
        break;
    }
    if (status != learning::UpdateStatus::kOk) return outcome(status, why);
    learned_from_ = d.trial;
    return phase == kProbePerturbed ? Outcome::kLearned : Outcome::kProbe;
  }

  // The probes are measurements, not learning: the guard judges the learning trials only.
  bool judged_by_guard(int trial) const override { return phase_of(trial) == kLearn; }

  const char* rollout(int trial) const override {
    static const char* const kNames[] = {"learn", "probe_mean", "probe_perturbed"};
    return kNames[phase_of(trial)];
  }

  // [trial last learned from, a_k, e_k, y(a_hat)].
  std::vector<double> save_state() const override {
    std::vector<double> s{static_cast<double>(learned_from_)};
    append(s, a_);
    append(s, e_);
    append(s, y_mean_);
    return s;
  }
  void restore_state(const std::vector<double>& s) override {
    if (s.empty()) throw std::invalid_argument("model-free ILC: saved state too short");
    std::size_t at = 1;
    Eigen::VectorXd a = take(s, at), e = take(s, at), y = take(s, at);
    if (at != s.size() || a.size() != ilc_.size() || e.size() != ilc_.size() || y.size() != ilc_.size()) {
      throw std::invalid_argument("model-free ILC: saved state of another shape");
    }
    learned_from_ = static_cast<int>(s[0]);
    a_ = std::move(a);
    e_ = std::move(e);
    y_mean_ = std::move(y);
  }

 private:
  learning::ModelFreeIlc ilc_;
  bool on_reference_;
  int learned_from_ = 0;  // the trial the last update was learned from
  Eigen::VectorXd a_, e_, y_mean_;  // a_k, e_k of the iteration's learning trial; y(a_hat)
};

}  // namespace

std::unique_ptr<LearningLaw> make_model_free_ilc(const config::ExperimentConfig& cfg) {
  return std::make_unique<ModelFreeIlcLaw>(cfg);
}

// No model is given: the check judges the law on the plant's linear part (the loop's under
// its PID for a reference offset, an LTI plant's own), where the probes' difference is
// exactly beta G^T e: the error map I - beta G G^T of gradient ILC with the exact model,
// its symbol 1 - beta |G|^2.
ConvergenceReport check_model_free_ilc(const config::ExperimentConfig& cfg) {
  Eigen::VectorXd g;
  ConvergenceReport r = report_on_learned_response(cfg, g);
  if (!r.applies) return r;
  const double h = cfg.sample_time_s, beta = cfg.learning.model_free.beta;
  const Response l = [&](double w) { return beta * std::conj(impulse_response_symbol(g, h, w)); };
  const FrequencyCondition fc = frequency_condition(g, h, l, {});
  classify_learning(r, g, fc.sup, cfg, l, {}, 2);
  r.figures.push_back({"sup |1 - beta |G|^2|", r.monotonic_factor, "< 1: monotonic convergence (per iteration of 3 trials)"});
  double peak = 0.0;
  for (const auto& p : fc.curve) peak = std::max(peak, std::abs(impulse_response_symbol(g, h, p.w_rad_s)));
  if (peak > 0.0) {
    r.figures.push_back({"2 / sup |G|^2", 2.0 / (peak * peak), "the bound on beta (G: the linear part, not known to the law)"});
    char buf[120];
    std::snprintf(buf, sizeof buf, "monotonic with beta below %.4g (2 / sup|G|^2 of the linear part)", 2.0 / (peak * peak));
    r.suggestion = r.verdict != Verdict::kMonotonic ? buf : "";
  }
  r.warnings.push_back("model-free: no model is used; the check assumes the plant is its linear part, where the "
                       "probes measure G^T e exactly. Left out: the nonlinear terms (the probes measure the Jacobian "
                       "at the mean a_hat, not at a_k), noise in the probes (amplified by 1/alpha), and that the "
                       "verdict counts ILC iterations of three trials each");
  // The probes measure the real plant, not this model: a contraction within kTrustedMargin
  // of 1 (frequencies the loop hardly passes) is not one the law can be held to. Measured
  // (verdicts_hold): the flexible drive, margin 8e-11, e_RMS rose by 6e-5 of itself over
  // some 40 of its 300 learning iterations before falling again. Claimed then: asymptotic,
  // with the guard's bound on the way (learning.accept: asymptotic runs it).
  constexpr double kTrustedMargin = 1e-3;
  if (r.verdict == Verdict::kMonotonic && 1.0 - r.monotonic_factor < kTrustedMargin) {
    r.verdict = Verdict::kAsymptotic;
    r.converges = true;
    r.worst_growth = std::max(r.worst_growth, 1.0);
    char buf[240];
    std::snprintf(buf, sizeof buf, "model-free: the linear part contracts by %.10g per iteration, within %g of 1 where "
                  "the loop passes little: on the real plant that is not a monotonic guarantee, so asymptotic only",
                  r.monotonic_factor, kTrustedMargin);
    r.warnings.push_back(buf);
  }
  return r;
}

}  // namespace iterum::supervisor::laws
