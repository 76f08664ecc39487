// Cross-coupled ILC on two axes: each axis' own law (PerAxisLaw: any of the filtered-ILC
// family, from its axis' config), then the synchronisation error e1 - e2 learned with its
// own gain and filter (learning/cross_coupled_ilc.hpp) into the same learned signal, plus
// on the first axis and minus on the second. The learned signal carries the coupling's past
// corrections into the next trial, as it does each axis' own: the record's applied signal
// is what both learn from.
#include "learning/cross_coupled_ilc.hpp"
#include "supervisor/laws/laws.hpp"

namespace iterum::supervisor::laws {
namespace {

class CrossCoupledLaw final : public LearningLaw {
 public:
  CrossCoupledLaw(const config::ExperimentConfig& cfg, std::unique_ptr<LearningLaw> per_axis)
      : n_(cfg.samples_per_trial()), axes_(std::move(per_axis)), coupling_(coupling(cfg)) {}

  roles::LearningUpdate initial_update() const override { return axes_->initial_update(); }

  Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) override {
    const Outcome o = axes_->update(in, next, why);
    if (o != Outcome::kLearned) return o;
    Eigen::VectorXd& u = next.reference_offset_m.size() == 2 * n_ ? next.reference_offset_m : next.feedforward_V;
    if (u.size() != 2 * n_) {
      if (why) *why = "cross-coupling: the axes' law learned no signal of two axes";
      return Outcome::kRejected;
    }
    const Eigen::VectorXd e = in.data.error_m();
    const auto status = coupling_.update(e.head(n_), e.tail(n_), u.head(n_), u.tail(n_));
    return outcome(status, why);
  }

  bool judged_by_guard(int trial) const override { return axes_->judged_by_guard(trial); }
  std::string recorded(const TrialInput& in, const std::vector<TrialSummary>& trials,
                       const std::string& results_dir) override {
    return axes_->recorded(in, trials, results_dir);
  }
  std::vector<double> save_state() const override { return axes_->save_state(); }
  void restore_state(const std::vector<double>& state) override { axes_->restore_state(state); }

 private:
  static learning::CrossCoupling coupling(const config::ExperimentConfig& cfg) {
    const auto& x = cfg.learning.cross_coupling;
    return learning::CrossCoupling({x.gamma_p, 0.0, x.lead}, {x.q_order, x.q_cutoff_hz}, cfg.sample_time_s);
  }
  Eigen::Index n_;
  std::unique_ptr<LearningLaw> axes_;
  learning::CrossCoupling coupling_;
};

}  // namespace

std::unique_ptr<LearningLaw> make_cross_coupled(const config::ExperimentConfig& cfg, std::unique_ptr<LearningLaw> per_axis) {
  return std::make_unique<CrossCoupledLaw>(cfg, std::move(per_axis));
}

}  // namespace iterum::supervisor::laws
