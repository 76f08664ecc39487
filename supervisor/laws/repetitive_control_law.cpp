// Repetitive control (5.3) through the LearningLaw interface: one "trial" is one period T
// of the reference; the state carries over, so the law keeps u_{i-1} and e_{i-1}.
#include <cmath>

#include "learning/repetitive_control.hpp"
#include "supervisor/laws/laws.hpp"

namespace iterum::supervisor::laws {
namespace {

learning::RepetitiveControl make_rc(const config::ExperimentConfig& cfg) {
  const auto& rc = cfg.learning.rc;
  const int period = cfg.samples_per_trial() - 1;  // T: the last sample opens the next period
  const int assumed = static_cast<int>(std::lround(rc.assumed_delay_s / cfg.sample_time_s));
  return rc.usual ? learning::RepetitiveControl::usual(rc.gain, period)
                  : learning::RepetitiveControl::delay_compensating(rc.gain, period, assumed);
}

class RepetitiveControlLaw final : public LearningLaw {
 public:
  explicit RepetitiveControlLaw(const config::ExperimentConfig& cfg) : cfg_(cfg), rc_(make_rc(cfg)) {}

  roles::LearningUpdate initial_update() const override {
    roles::LearningUpdate u;
    if (cfg_.learning.rc.initial_input_is_reference) {
      // Section 5.4's first cycle: the reference itself as the input (its figures imply it).
      const auto xd = roles::desired_trajectory(cfg_);
      u.feedforward_V.resize(static_cast<Eigen::Index>(xd.size()));
      for (std::size_t k = 0; k < xd.size(); ++k) u.feedforward_V[static_cast<Eigen::Index>(k)] = xd[k].position_m;
    }
    return u;
  }

  Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) override {
    // (5.3): u_{i+1} from u_{i-1}, e_{i-1} and e_i; e_i(1..T) are samples 1..N of the trial.
    const Eigen::Index n = in.data.samples();
    const Eigen::Index t = n - 1;
    const Eigen::VectorXd e_i = in.data.error_m().tail(t);
    const Eigen::VectorXd u_i = in.applied_feedforward.head(t);
    if (input_two_back_.size() != t) {  // first boundary: u_{-1} = u_0, e_{-1} = 0
      input_two_back_ = u_i;
      error_two_back_.setZero(t);
    }
    Eigen::VectorXd u_next(t);
    const auto status = rc_.update(input_two_back_, error_two_back_, e_i, u_next);
    if (status == learning::UpdateStatus::kOk) {
      input_two_back_ = u_i;
      error_two_back_ = e_i;
      next.feedforward_V.resize(n);
      next.feedforward_V.head(t) = u_next;
      next.feedforward_V[t] = u_next[t - 1];  // sample N is the next period's first: never applied
    }
    return outcome(status, why);
  }

  std::vector<double> save_state() const override {
    std::vector<double> s;
    append(s, input_two_back_);
    append(s, error_two_back_);
    return s;
  }
  void restore_state(const std::vector<double>& s) override {
    std::size_t at = 0;
    Eigen::VectorXd u = take(s, at), e = take(s, at);
    if (at != s.size() || u.size() != e.size()) throw std::invalid_argument("repetitive control: bad saved state");
    input_two_back_ = std::move(u);
    error_two_back_ = std::move(e);
  }

 private:
  const config::ExperimentConfig& cfg_;
  learning::RepetitiveControl rc_;
  Eigen::VectorXd input_two_back_, error_two_back_;  // u_{i-1}, e_{i-1} of (5.3)
};

}  // namespace

std::unique_ptr<LearningLaw> make_repetitive_control(const config::ExperimentConfig& cfg) {
  return std::make_unique<RepetitiveControlLaw>(cfg);
}

}  // namespace iterum::supervisor::laws
