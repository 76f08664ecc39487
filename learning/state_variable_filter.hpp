// State-variable filter H_f(s) = w0 / (s² + c1 s + w0) of thesis (2.25)-(2.28).
//
// The filter is realised in the controllable canonical form of its own output,
//     z = [x_f, ẋ_f]ᵀ,   ż = A z + B w,   A = [0 1; -w0 -c1],   B = [0; w0],
// so ẋ_f is a state and ẍ_f = w0 (w - x_f) - c1 ẋ_f follows algebraically from the state
// and the current input: the filtered signal and its first two derivatives are produced
// without differentiating any measurement (the point of section 2.4.2, after [60]).
//
// Discretisation: exact, at the sample time h, for an assumed input shape between
// samples, computed once in the constructor from one matrix exponential of the augmented
// system [A B 0; 0 0 1/h; 0 0 0] h (scaling and squaring of a Taylor series, fixed-size):
//   - InputHold::kZeroOrder: w is constant over each sample interval. This is exact for
//     the control voltage u, which the plant receives through a zero-order hold, so the
//     filtered u_f, u̇_f are the true continuous-time values at the sampling instants.
//   - InputHold::kFirstOrder: w is linear between consecutive samples (triangle hold).
//     This is the right shape for samples of a smooth signal such as the position x or
//     sin(2πf x): its error is O(h²) instead of the O(h) (a half-sample lag) of a ZOH.
// Both are exact discretisations of the same continuous filter, so the regression (2.28)
// assembled from them holds up to the interpolation error of the smooth signals only.
// Unlike a Tustin or Euler discretisation no frequency warping or stability limit on
// w0 h enters, and ẋ_f, ẍ_f remain the derivatives of the continuous filter output.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>

namespace iterum::learning {

struct SecondOrderFilterCoefficients {
  double w0_per_s2 = 0.0;  // H_f(s) = w0 / (s² + c1 s + w0): DC gain 1
  double c1_per_s = 0.0;
  // Section 2.5: H_f(s) = 2400 / (s² + 110 s + 2400), poles at -30 and -80 rad/s.
  static SecondOrderFilterCoefficients section_2_5() { return {2400.0, 110.0}; }
  // Section 2.6 (experiment): H_f(s) = 500 / (s² + 60 s + 500).
  static SecondOrderFilterCoefficients section_2_6() { return {500.0, 60.0}; }
};

enum class InputHold { kZeroOrder, kFirstOrder };

struct FilterOutput {
  double value = 0.0;              // x_f
  double first_derivative = 0.0;   // ẋ_f
  double second_derivative = 0.0;  // ẍ_f
};

namespace detail {
// exp(M) for a small fixed-size matrix: scale to ‖M‖∞ ≤ 1/2, 20-term Taylor, square back.
// Also the PID tuner's (pid_autotuner.cpp). Kept instead of Eigen's MatrixFunctions
// .exp() (plant/, convergence.cpp) for byte-identical results: for section 2.5's filter
// at h = 0.4 ms Eigen's Padé exp differs in the last 1-4 ulps of Φ (e.g. Φ(1,1)
// 0.95676750360955765 vs ...809), which changes ch2_rls_pmlm's and ch2_rls_pmlm_robust's
// trial_001.csv (last %.10g digit of control, error, estimates) and ch2_rls_pmlm's e_rms
// by 2.3e-12 relative.
template <int N>
Eigen::Matrix<double, N, N> small_matrix_exponential(const Eigen::Matrix<double, N, N>& m) {
  using Mat = Eigen::Matrix<double, N, N>;
  const double norm = m.cwiseAbs().rowwise().sum().maxCoeff();
  int squarings = 0;
  double scale = 1.0;
  while (norm * scale > 0.5) {
    scale *= 0.5;
    ++squarings;
  }
  const Mat a = m * scale;
  Mat term = Mat::Identity();
  Mat sum = Mat::Identity();
  for (int k = 1; k <= 20; ++k) {
    term = (term * a / static_cast<double>(k)).eval();
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = (sum * sum).eval();
  return sum;
}
}  // namespace detail

class StateVariableFilter {
 public:
  // Throws std::invalid_argument unless w0 > 0, c1 > 0 (a stable filter) and h > 0, finite.
  StateVariableFilter(const SecondOrderFilterCoefficients& coefficients, double sample_time_s, InputHold hold)
      : c_(coefficients), h_(sample_time_s), hold_(hold) {
    if (!(c_.w0_per_s2 > 0.0) || !std::isfinite(c_.w0_per_s2)) {
      throw std::invalid_argument("StateVariableFilter: w0 must be positive and finite");
    }
    if (!(c_.c1_per_s > 0.0) || !std::isfinite(c_.c1_per_s)) {
      throw std::invalid_argument("StateVariableFilter: c1 must be positive and finite (stable filter)");
    }
    if (!(h_ > 0.0) || !std::isfinite(h_)) {
      throw std::invalid_argument("StateVariableFilter: sample time must be positive and finite");
    }
    // Augmented generator: ż = A z + B w, ẇ = s / h, ṡ = 0 with s = w(t_k) - w(t_{k-1}).
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    m(0, 1) = 1.0;
    m(1, 0) = -c_.w0_per_s2;
    m(1, 1) = -c_.c1_per_s;
    m(1, 2) = c_.w0_per_s2;
    m(2, 3) = 1.0 / h_;
    const Eigen::Matrix4d e = detail::small_matrix_exponential<4>(m * h_);
    phi_ = e.topLeftCorner<2, 2>();
    gamma_hold_ = e.block<2, 1>(0, 2);   // ∫₀ʰ e^{Aσ} dσ B
    gamma_ramp_ = e.block<2, 1>(0, 3);   // ∫₀ʰ e^{A(h-τ)} B τ/h dτ
    reset(0.0);
  }

  // DC steady state for a constant input: x_f = w, ẋ_f = ẍ_f = 0.
  void reset(double input) {
    z_ << input, 0.0;
    last_input_ = input;
  }

  // Advance from t_{k-1} to t_k. kZeroOrder: `input` is the value held over (t_{k-1}, t_k];
  // kFirstOrder: `input` is the sample w(t_k), joined linearly to the previous one.
  // The caller passes finite values (a non-finite input poisons the state).
  FilterOutput update(double input) {
    if (hold_ == InputHold::kZeroOrder) {
      z_ = phi_ * z_ + gamma_hold_ * input;
    } else {
      z_ = phi_ * z_ + gamma_hold_ * last_input_ + gamma_ramp_ * (input - last_input_);
    }
    last_input_ = input;
    return output();
  }

  // At t_k; for kZeroOrder, ẍ_f is the left limit (input still at the held value).
  FilterOutput output() const {
    return {z_(0), z_(1), c_.w0_per_s2 * (last_input_ - z_(0)) - c_.c1_per_s * z_(1)};
  }

  const SecondOrderFilterCoefficients& coefficients() const { return c_; }
  double sample_time_s() const { return h_; }
  InputHold hold() const { return hold_; }
  const Eigen::Matrix2d& transition() const { return phi_; }

 private:
  SecondOrderFilterCoefficients c_;
  double h_;
  InputHold hold_;
  Eigen::Matrix2d phi_;
  Eigen::Vector2d gamma_hold_;
  Eigen::Vector2d gamma_ramp_;
  Eigen::Vector2d z_;
  double last_input_ = 0.0;  // w(t_k), or the value held over the last interval
};

}  // namespace iterum::learning
