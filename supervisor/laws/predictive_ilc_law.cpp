// Predictive ILC (6.20), optionally with the observer (6.21)-(6.23), through the
// LearningLaw interface: the lifted nominal model is built and factorised once per run.
#include <cmath>
#include <optional>

#include "learning/lifted_model.hpp"
#include "learning/predictive_ilc.hpp"
#include "plant/lti_plant.hpp"
#include "supervisor/laws/laws.hpp"

namespace iterum::supervisor::laws {
namespace {

class PredictiveIlcLaw final : public LearningLaw {
 public:
  explicit PredictiveIlcLaw(const config::ExperimentConfig& cfg) {
    const auto& pr = cfg.learning.predictive;
    const NominalLti n = nominal_lti(pr.nominal, cfg, "predictive ILC");
    const plant::StateSpace& d = n.d;
    relative_degree_ = n.relative_degree;
    // The lifted window maps u(0..N-1) to y(r..r+N-1), r the relative degree.
    learning::LiftedModelOptions lo;
    lo.relative_degree = relative_degree_;
    lo.build_dense = !pr.riccati;
    lifted_.emplace(learning::LiftedModel::time_invariant(d.A, Eigen::MatrixXd(d.B), Eigen::MatrixXd(d.C),
                                                          Eigen::MatrixXd::Constant(1, 1, d.D),
                                                          cfg.samples_per_trial() - relative_degree_, lo));
    const auto solver = pr.riccati ? learning::PredictiveIlcSolver::kRiccati : learning::PredictiveIlcSolver::kDense;
    if (pr.observer_gain > 0) {
      observer_.emplace(*lifted_, pr.horizon, pr.gamma, pr.observer_gain, solver);
    } else {
      pilc_.emplace(*lifted_, pr.horizon, pr.gamma, solver);
    }
  }

  Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) override {
    // (6.20): u_{i+1} = u_i + L e_i on the lifted window; samples past it keep the last input.
    const Eigen::Index n = in.data.samples();
    const Eigen::Index len = n - relative_degree_;
    const Eigen::VectorXd u_i = in.applied_feedforward.head(len);
    const Eigen::VectorXd e_i = in.data.error_m().segment(relative_degree_, len);
    Eigen::VectorXd u_next(len);
    const auto status = pilc_ ? pilc_->update(u_i, e_i, u_next) : observer_->update(u_i, e_i, u_next);
    if (status == learning::UpdateStatus::kOk) {
      next.feedforward_V = Eigen::VectorXd::Constant(n, u_next[len - 1]);
      next.feedforward_V.head(len) = u_next;
    }
    return outcome(status, why);
  }

  // The plain law is memoryless; the observer carries e_{i/i} and u_i.
  std::vector<double> save_state() const override {
    std::vector<double> s;
    if (!observer_) return s;
    s.push_back(observer_->has_prior() ? 1.0 : 0.0);
    append(s, observer_->error_estimate());
    append(s, observer_->previous_input());
    return s;
  }
  void restore_state(const std::vector<double>& s) override {
    if (!observer_) return LearningLaw::restore_state(s);
    if (s.empty()) throw std::invalid_argument("predictive ILC: bad saved state");
    std::size_t at = 1;
    const Eigen::VectorXd e = take(s, at), u = take(s, at);
    if (at != s.size()) throw std::invalid_argument("predictive ILC: bad saved state");
    observer_->restore(s[0] != 0.0, e, u);
  }

 private:
  int relative_degree_ = 1;
  std::optional<learning::LiftedModel> lifted_;
  std::optional<learning::PredictiveIlc> pilc_;
  std::optional<learning::PredictiveIlcObserver> observer_;
};

}  // namespace

std::unique_ptr<LearningLaw> make_predictive_ilc(const config::ExperimentConfig& cfg) {
  return std::make_unique<PredictiveIlcLaw>(cfg);
}

}  // namespace iterum::supervisor::laws
