// The "smart device" of thesis Figures 2.6/2.7: from the measured position x and the
// applied voltage u alone it identifies θ = [a b A1 A2] of the ripple model (2.15)
//     ẍ = -a ẋ + b u - [A1 sin(2πf x) + A2 cos(2πf x)]
// on line with RLS (2.21)-(2.23) on the filtered regression (2.26)-(2.28), and returns the
// adaptive feedforward of (2.18) (inverse-model part + ripple part, (2.16)). The PID
// feedback is the caller's (learning/pid_controller.hpp).
//
// Units: x in m, u in V, f in 1/m (the thesis' 0.0143 /mm is 14.3 /m; see
// spatial_frequency_per_m_from_per_mm), a in 1/s, b in m/(V s²), A1, A2 in m/s².
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>

#include "learning/rls_estimator.hpp"
#include "learning/state_variable_filter.hpp"
#include "learning/trajectory.hpp"

namespace iterum::learning {

constexpr double spatial_frequency_per_m_from_per_mm(double per_mm) { return per_mm * 1e3; }

struct AdaptiveRippleFeedforwardConfig {
  double sample_time_s = 0.0;
  double ripple_spatial_frequency_per_m = 0.0;  // f of sin(2π f x); section 2.3: 14.3 /m
  SecondOrderFilterCoefficients filter = SecondOrderFilterCoefficients::section_2_5();
  // θ̂(0) = [â b̂ Â1 Â2]ᵀ and P(0); section 2.5: [0 1 0 0]ᵀ and 1e5 I.
  Eigen::Vector4d initial_estimate = Eigen::Vector4d(0.0, 1.0, 0.0, 0.0);
  Eigen::Matrix4d initial_covariance = 1e5 * Eigen::Matrix4d::Identity();
  // b̂ guard for the division in (2.18) ("b̂ must be non-zero"): an RLS estimate is used for
  // the feedforward only if it is finite and b̂ >= this floor (> 0; b = K_f/(R M) > 0
  // physically). Otherwise the last accepted estimate is kept and the status says so.
  double min_gain_estimate_m_per_V_s2 = 0.1;
  // Hold assumed between samples for x, sin(2πf x), cos(2πf x) (smooth signals); u always
  // uses the zero-order hold it is applied with. See state_variable_filter.hpp.
  InputHold measurement_hold = InputHold::kFirstOrder;
};

struct RippleModelEstimate {
  double a_per_s = 0.0;
  double b_m_per_V_s2 = 0.0;
  double a1_m_per_s2 = 0.0;
  double a2_m_per_s2 = 0.0;
  static RippleModelEstimate from(const Eigen::Vector4d& theta) { return {theta(0), theta(1), theta(2), theta(3)}; }
};

enum class FeedforwardStatus {
  kOk,
  kNonFiniteInput,        // x, u or the reference not finite: nothing updated, last output repeated
  kRlsRejected,           // RLS refused the step (P would lose positive definiteness, or a
                          // non-finite regressor): estimate and P held
  kGainEstimateRejected,  // RLS estimate non-finite or b̂ below the floor: feedforward on the last accepted one
};

struct AdaptiveFeedforwardOutput {
  double inverse_V = 0.0;  // u_ff,inverse = (ẍ_d + â ẋ_d) / b̂
  double ripple_V = 0.0;   // u_ff,ripple = (Â1 sin(2πf x) + Â2 cos(2πf x)) / b̂
  FeedforwardStatus status = FeedforwardStatus::kOk;
  double total_V() const { return inverse_V + ripple_V; }
};

class AdaptiveRippleFeedforward {
 public:
  // Throws std::invalid_argument on a bad sample time, frequency, filter, b̂ floor,
  // P(0) (symmetric positive definite required) or a θ̂(0) whose b̂ is below the floor.
  explicit AdaptiveRippleFeedforward(const AdaptiveRippleFeedforwardConfig& config)
      : cfg_(validated(config)),
        x_filter_(cfg_.filter, cfg_.sample_time_s, cfg_.measurement_hold),
        sin_filter_(cfg_.filter, cfg_.sample_time_s, cfg_.measurement_hold),
        cos_filter_(cfg_.filter, cfg_.sample_time_s, cfg_.measurement_hold),
        u_filter_(cfg_.filter, cfg_.sample_time_s, InputHold::kZeroOrder),
        rls_(cfg_.initial_estimate, cfg_.initial_covariance) {
    reset();
  }

  // A new trial of a repeated motion: the signals start afresh (the filters settle on
  // the first sample again), what was learned (θ̂, P) carries over.
  void restart_signals() {
    started_ = false;
    last_ = {};
  }

  void reset() {
    rls_.reset();
    applied_ = cfg_.initial_estimate;
    started_ = false;
    regressor_.setZero();
    last_ = {};
  }

  // One sample at t_k. position_m: measured x(t_k); applied_control_V: the voltage held
  // over (t_{k-1}, t_k], i.e. the total u of the previous call (0 before the first move);
  // reference: x_d, ẋ_d, ẍ_d at t_k. Order: filter, RLS step, guard, then (2.18) with the
  // accepted θ̂(t_k) and the measured x(t_k). The first call sets the filters to the DC
  // steady state of its inputs (no start-up transient in the regression).
  AdaptiveFeedforwardOutput update(double position_m, double applied_control_V, const TrajectoryPoint& reference) {
    if (!std::isfinite(position_m) || !std::isfinite(applied_control_V) || !std::isfinite(reference.position_m) ||
        !std::isfinite(reference.velocity_m_s) || !std::isfinite(reference.acceleration_m_s2)) {
      AdaptiveFeedforwardOutput held = last_;
      held.status = FeedforwardStatus::kNonFiniteInput;
      return held;
    }
    const double angle = kTwoPi * cfg_.ripple_spatial_frequency_per_m * position_m;
    const double s = std::sin(angle), c = std::cos(angle);
    if (!started_) {
      x_filter_.reset(position_m);
      sin_filter_.reset(s);
      cos_filter_.reset(c);
      u_filter_.reset(applied_control_V);
      started_ = true;
    }
    const FilterOutput xf = x_filter_.update(position_m);  // (2.26)
    const FilterOutput uf = u_filter_.update(applied_control_V);
    const FilterOutput sf = sin_filter_.update(s);
    const FilterOutput cf = cos_filter_.update(c);
    regressor_ << -xf.first_derivative, uf.value, -sf.value, -cf.value;  // φ_f of (2.28)

    FeedforwardStatus status = FeedforwardStatus::kOk;
    if (rls_.update(regressor_, xf.second_derivative) != RlsStatus::kOk) {
      status = FeedforwardStatus::kRlsRejected;
    } else if (acceptable(rls_.estimate())) {
      applied_ = rls_.estimate();
    } else {
      status = FeedforwardStatus::kGainEstimateRejected;
    }

    // thesis (2.18), feedforward part
    const double inv_b = 1.0 / applied_(1);
    last_.inverse_V = (reference.acceleration_m_s2 + applied_(0) * reference.velocity_m_s) * inv_b;
    last_.ripple_V = (applied_(2) * s + applied_(3) * c) * inv_b;
    last_.status = status;
    return last_;
  }

  // The RLS estimate θ̂ = [â b̂ Â1 Â2] and the one the feedforward uses (they differ only
  // after kGainEstimateRejected).
  const Eigen::Vector4d& estimate() const { return rls_.estimate(); }
  const Eigen::Vector4d& applied_estimate() const { return applied_; }
  RippleModelEstimate model() const { return RippleModelEstimate::from(applied_); }
  const Eigen::Matrix4d& covariance() const { return rls_.covariance(); }
  const Eigen::Vector4d& regressor() const { return regressor_; }  // φ_f(t_k) of the last update
  const AdaptiveRippleFeedforwardConfig& config() const { return cfg_; }

 private:
  static constexpr double kTwoPi = 6.283185307179586476925286766559;

  static AdaptiveRippleFeedforwardConfig validated(const AdaptiveRippleFeedforwardConfig& c) {
    if (!(c.sample_time_s > 0.0) || !std::isfinite(c.sample_time_s)) {
      throw std::invalid_argument("AdaptiveRippleFeedforward: sample time must be positive and finite");
    }
    if (!(c.ripple_spatial_frequency_per_m > 0.0) || !std::isfinite(c.ripple_spatial_frequency_per_m)) {
      throw std::invalid_argument("AdaptiveRippleFeedforward: ripple spatial frequency must be positive and finite");
    }
    if (!(c.min_gain_estimate_m_per_V_s2 > 0.0) || !std::isfinite(c.min_gain_estimate_m_per_V_s2)) {
      throw std::invalid_argument("AdaptiveRippleFeedforward: the b-estimate floor must be positive and finite");
    }
    if (!c.initial_estimate.allFinite() || !(c.initial_estimate(1) >= c.min_gain_estimate_m_per_V_s2)) {
      throw std::invalid_argument("AdaptiveRippleFeedforward: initial estimate must be finite with b >= the floor");
    }
    return c;  // filter and P(0) are checked by their own constructors
  }

  bool acceptable(const Eigen::Vector4d& theta) const {
    return theta.allFinite() && theta(1) >= cfg_.min_gain_estimate_m_per_V_s2;
  }

  AdaptiveRippleFeedforwardConfig cfg_;
  StateVariableFilter x_filter_, sin_filter_, cos_filter_, u_filter_;
  RlsEstimator<4> rls_;
  Eigen::Vector4d applied_;
  Eigen::Vector4d regressor_;
  bool started_ = false;
  AdaptiveFeedforwardOutput last_{};
};

}  // namespace iterum::learning
