// Discrete PID feedback of thesis (2.17): u_fb = K_p e + K_i ∫e dt + K_d ė, e = x_d - x.
// Gains in the thesis' units, on the error in µm: V/µm, V/(µm·s), V·s/µm (section 2.6:
// K_p = 0.045, K_i = 0.035, K_d = 0.0001). Sampled form: rectangular (backward) integral
// I_k = I_{k-1} + h e_k, backward-difference derivative (e_k - e_{k-1}) / h (zero on the
// first sample after construction or reset), no derivative filter, no anti-windup (the
// thesis specifies neither).
#pragma once

#include <cmath>
#include <stdexcept>

namespace iterum::learning {

struct PidGains {
  double kp_V_per_um = 0.0;
  double ki_V_per_um_s = 0.0;
  double kd_V_s_per_um = 0.0;
  // Section 2.6, "coarsely tuned".
  static PidGains section_2_6() { return {0.045, 0.035, 0.0001}; }
  static PidGains section_4_3_pid1() { return {0.045, 0.03, 0.0002}; }      // section 4.3
  static PidGains section_4_3_pid2() { return {0.7436, 0.2612, 0.0051}; }   // thesis (4.17)
  static PidGains section_4_3_final() { return {0.7886, 0.2912, 0.0053}; }  // section 4.3
};

enum class PidStatus {
  kOk,
  kNonFiniteInput  // reference or position not finite: state untouched, last output repeated
};

struct PidOutput {
  double voltage_V = 0.0;
  PidStatus status = PidStatus::kOk;
};

class PidController {
 public:
  // Throws std::invalid_argument on non-finite or negative gains or a non-positive sample time.
  PidController(const PidGains& gains, double sample_time_s) : g_(gains), h_(sample_time_s) {
    const double all[] = {g_.kp_V_per_um, g_.ki_V_per_um_s, g_.kd_V_s_per_um};
    for (double k : all) {
      if (!std::isfinite(k) || k < 0.0) throw std::invalid_argument("PidController: gains must be finite and >= 0");
    }
    if (!(h_ > 0.0) || !std::isfinite(h_)) {
      throw std::invalid_argument("PidController: sample time must be positive and finite");
    }
  }

  void reset() {
    integral_um_s_ = 0.0;
    previous_error_um_ = 0.0;
    has_previous_ = false;
    last_output_V_ = 0.0;
  }

  PidOutput update(double reference_m, double position_m) {
    if (!std::isfinite(reference_m) || !std::isfinite(position_m)) {
      return {last_output_V_, PidStatus::kNonFiniteInput};
    }
    const double e_um = (reference_m - position_m) * 1e6;
    integral_um_s_ += h_ * e_um;
    const double de_um_s = has_previous_ ? (e_um - previous_error_um_) / h_ : 0.0;
    previous_error_um_ = e_um;
    has_previous_ = true;
    last_output_V_ = g_.kp_V_per_um * e_um + g_.ki_V_per_um_s * integral_um_s_ + g_.kd_V_s_per_um * de_um_s;
    return {last_output_V_, PidStatus::kOk};
  }

  const PidGains& gains() const { return g_; }
  double sample_time_s() const { return h_; }
  double integral_um_s() const { return integral_um_s_; }

 private:
  PidGains g_;
  double h_;
  double integral_um_s_ = 0.0;
  double previous_error_um_ = 0.0;
  bool has_previous_ = false;
  double last_output_V_ = 0.0;
};

}  // namespace iterum::learning
