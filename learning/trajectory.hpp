// Reference trajectories. Pure functions of time; SI units (m, m/s, m/s^2).
#pragma once

#include <cmath>
#include <stdexcept>

namespace iterum::learning {

struct TrajectoryPoint {
  double position_m = 0.0;
  double velocity_m_s = 0.0;
  double acceleration_m_s2 = 0.0;
};

// Minimum-jerk point-to-point move of thesis (2.29) from start to start + travel in
// move_time, optionally followed by the mirrored move back (period 2 * move_time), which
// is the reciprocating 6 s trajectory of section 3.4 (Figure 3.4).
class MinimumJerkTrajectory {
 public:
  MinimumJerkTrajectory(double start_m, double travel_m, double move_time_s, bool return_to_start)
      : start_m_(start_m), travel_m_(travel_m), move_time_s_(move_time_s), return_(return_to_start) {
    if (!(move_time_s_ > 0.0)) throw std::invalid_argument("MinimumJerkTrajectory: move time must be positive");
  }

  double period_s() const { return return_ ? 2.0 * move_time_s_ : move_time_s_; }

  TrajectoryPoint at(double t_s) const {
    if (t_s <= 0.0) return {start_m_, 0.0, 0.0};
    if (t_s < move_time_s_) return forward(t_s, start_m_, travel_m_);
    if (!return_ || t_s >= 2.0 * move_time_s_) {
      return {return_ ? start_m_ : start_m_ + travel_m_, 0.0, 0.0};
    }
    return forward(t_s - move_time_s_, start_m_ + travel_m_, -travel_m_);
  }

 private:
  // (2.29): x = x_b + (x_f - x_b)(10τ³ - 15τ⁴ + 6τ⁵), τ = t / (t_f - t_b).
  TrajectoryPoint forward(double t, double from, double delta) const {
    const double T = move_time_s_;
    const double s = t / T;
    const double s2 = s * s, s3 = s2 * s;
    TrajectoryPoint p;
    p.position_m = from + delta * (10 * s3 - 15 * s3 * s + 6 * s3 * s2);
    p.velocity_m_s = delta / T * (30 * s2 - 60 * s3 + 30 * s3 * s);
    p.acceleration_m_s2 = delta / (T * T) * (60 * s - 180 * s2 + 120 * s3);
    return p;
  }

  double start_m_, travel_m_, move_time_s_;
  bool return_;
};

// Constant velocity from start for duration (section 2.3's 1 mm/s identification run):
// the velocity steps at t = 0, as when a drive is jogged.
class ConstantVelocityTrajectory {
 public:
  ConstantVelocityTrajectory(double start_m, double velocity_m_s, double duration_s)
      : start_m_(start_m), velocity_m_s_(velocity_m_s), duration_s_(duration_s) {
    if (!(duration_s_ > 0.0)) throw std::invalid_argument("ConstantVelocityTrajectory: duration must be positive");
  }
  double period_s() const { return duration_s_; }
  TrajectoryPoint at(double t_s) const {
    if (t_s <= 0.0) return {start_m_, 0.0, 0.0};
    const double t = t_s < duration_s_ ? t_s : duration_s_;
    return {start_m_ + velocity_m_s_ * t, t_s < duration_s_ ? velocity_m_s_ : 0.0, 0.0};
  }

 private:
  double start_m_, velocity_m_s_, duration_s_;
};

// offset + amplitude sin(2 pi t / period + phase): the periodic references of chapters 4
// and 5 (phase -pi/2 with offset = amplitude starts at rest: amplitude (1 - cos)).
class SinusoidTrajectory {
 public:
  SinusoidTrajectory(double offset, double amplitude, double period_s, double phase_rad)
      : offset_(offset), amplitude_(amplitude), w_(6.283185307179586476925286766559 / period_s), phase_(phase_rad) {
    if (!(period_s > 0.0)) throw std::invalid_argument("SinusoidTrajectory: period must be positive");
  }
  TrajectoryPoint at(double t_s) const {
    const double a = w_ * t_s + phase_;
    return {offset_ + amplitude_ * std::sin(a), amplitude_ * w_ * std::cos(a), -amplitude_ * w_ * w_ * std::sin(a)};
  }

 private:
  double offset_, amplitude_, w_, phase_;
};

}  // namespace iterum::learning
