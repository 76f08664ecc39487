// Feedforward from the inverse of the dominant linear model (2.10) x'' = -a x' + b u:
// the standard controller's feedforward of section 3.4 and the first part of (2.16).
#pragma once

namespace iterum::learning {

struct LinearMotorModel {
  double a_per_s = 0.0;       // (2.8) a = K_f K_e / (R M)
  double b_m_per_V_s2 = 0.0;  // (2.9) b = K_f / (R M)
};

// u_ff = (x_d'' + a x_d') / b: the input that drives (2.10) exactly along x_d.
inline double inverse_model_feedforward_V(const LinearMotorModel& m, double velocity_m_s, double acceleration_m_s2) {
  return (acceleration_m_s2 + m.a_per_s * velocity_m_s) / m.b_m_per_V_s2;
}

}  // namespace iterum::learning
