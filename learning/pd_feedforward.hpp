// Standard controller of thesis section 3.4: PD feedback plus feedforward from the
// inverse of the dominant linear model (2.10) x'' = -a x' + b u.
// The PD gains are in the thesis' units: volts per µm and volts per µm/s.
#pragma once

#include <stdexcept>

namespace iterum::learning {

struct PdGains {
  double kp_V_per_um = 0.0;    // k'_p
  double kd_V_s_per_um = 0.0;  // k'_d
};

struct LinearMotorModel {
  double a_per_s = 0.0;       // (2.8) a = K_f K_e / (R M)
  double b_m_per_V_s2 = 0.0;  // (2.9) b = K_f / (R M)
};

// u_ff = (x_d'' + a x_d') / b: the input that drives (2.10) exactly along x_d.
inline double inverse_model_feedforward_V(const LinearMotorModel& m, double velocity_m_s,
                                          double acceleration_m_s2) {
  return (acceleration_m_s2 + m.a_per_s * velocity_m_s) / m.b_m_per_V_s2;
}

struct ControlOutput {
  double feedback_V = 0.0;
  double feedforward_V = 0.0;
  double total_V() const { return feedback_V + feedforward_V; }
};

// Discrete PD on the error to the (possibly learning-adjusted) reference; the
// derivative is the backward difference of the sampled error, so a reference offset
// learned by ILC enters through both terms, as in (3.12).
class PdFeedforwardController {
 public:
  PdFeedforwardController(const PdGains& gains, double sample_time_s) : g_(gains), h_(sample_time_s) {
    if (!(h_ > 0.0)) throw std::invalid_argument("PdFeedforwardController: sample time must be positive");
  }

  void reset() { has_previous_ = false; }

  ControlOutput update(double reference_m, double position_m, double feedforward_V) {
    const double e_um = (reference_m - position_m) * 1e6;
    const double de_um_s = has_previous_ ? (e_um - previous_error_um_) / h_ : 0.0;
    previous_error_um_ = e_um;
    has_previous_ = true;
    return {g_.kp_V_per_um * e_um + g_.kd_V_s_per_um * de_um_s, feedforward_V};
  }

 private:
  PdGains g_;
  double h_;
  double previous_error_um_ = 0.0;
  bool has_previous_ = false;
};

}  // namespace iterum::learning
