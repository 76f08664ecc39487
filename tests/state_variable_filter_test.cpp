#include "learning/state_variable_filter.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>

using iterum::learning::FilterOutput;
using iterum::learning::InputHold;
using iterum::learning::SecondOrderFilterCoefficients;
using iterum::learning::StateVariableFilter;

namespace {
// Section 2.5: H_f = 2400/(s² + 110 s + 2400) = 2400/((s + 30)(s + 80)).
const SecondOrderFilterCoefficients kHf = SecondOrderFilterCoefficients::section_2_5();
constexpr double kH = 4e-4;  // 2.5 kHz
constexpr double kPi = 3.14159265358979323846;
}  // namespace

TEST(StateVariableFilter, DcGainIsOneAndResetIsTheSteadyState) {
  StateVariableFilter f(kHf, kH, InputHold::kFirstOrder);
  FilterOutput y;
  for (int k = 0; k < 2500; ++k) y = f.update(0.7);  // 1 s ≫ 1/30 s
  EXPECT_NEAR(y.value, 0.7, 1e-12);
  EXPECT_NEAR(y.first_derivative, 0.0, 1e-11);
  EXPECT_NEAR(y.second_derivative, 0.0, 1e-9);
  StateVariableFilter g(kHf, kH, InputHold::kZeroOrder);
  g.reset(-3.0);
  y = g.update(-3.0);
  EXPECT_NEAR(y.value, -3.0, 1e-14);
  EXPECT_NEAR(y.first_derivative, 0.0, 1e-13);
}

TEST(StateVariableFilter, ZeroOrderHoldIsExactForAStep) {
  // Unit step from rest: y = 1 - (80 e^{-30t} - 30 e^{-80t})/50, ẏ = 48 (e^{-30t} - e^{-80t}),
  // ÿ = 48 (80 e^{-80t} - 30 e^{-30t}). A held input is exactly a step, so the samples match.
  StateVariableFilter f(kHf, kH, InputHold::kZeroOrder);
  double worst = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    const FilterOutput y = f.update(1.0);
    const double t = k * kH, e30 = std::exp(-30 * t), e80 = std::exp(-80 * t);
    worst = std::max({worst, std::abs(y.value - (1 - (80 * e30 - 30 * e80) / 50)),
                      std::abs(y.first_derivative - 48 * (e30 - e80)) / 48,
                      std::abs(y.second_derivative - 48 * (80 * e80 - 30 * e30)) / 2400});
  }
  EXPECT_LT(worst, 1e-13);
}

TEST(StateVariableFilter, FirstOrderHoldIsExactForARamp) {
  // w = t: Y = 2400/(s²(s+30)(s+80)) -> y = t - 11/240 + (8/150) e^{-30t} - 0.0075 e^{-80t}.
  StateVariableFilter f(kHf, kH, InputHold::kFirstOrder);
  double worst = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    const double t = k * kH, e30 = std::exp(-30 * t), e80 = std::exp(-80 * t);
    const FilterOutput y = f.update(t);
    worst = std::max({worst, std::abs(y.value - (t - 11.0 / 240 + 8.0 / 150 * e30 - 0.0075 * e80)),
                      std::abs(y.first_derivative - (1 - 1.6 * e30 + 0.6 * e80)),
                      std::abs(y.second_derivative - 48 * (e30 - e80)) / 48});
  }
  EXPECT_LT(worst, 1e-13);
}

namespace {
// Worst relative error of [x_f, ẋ_f, ẍ_f] against the steady-state response to
// w = sin(ωt), x_f = Im(H(jω) e^{jωt}), over 1 s after the transients (e^{-30t} < 1e-13).
// kZeroOrder is fed the value at the start of each interval (held over (t-h, t]).
std::array<double, 3> worst_sine_error(InputHold hold, double h, double w) {
  const std::complex<double> jw(0.0, w);
  const std::complex<double> hjw = kHf.w0_per_s2 / (jw * jw + kHf.c1_per_s * jw + kHf.w0_per_s2);
  StateVariableFilter f(kHf, h, hold);
  std::array<double, 3> worst{0.0, 0.0, 0.0};
  const int n = static_cast<int>(std::lround(2.0 / h));
  for (int k = 1; k <= n; ++k) {
    const double t = k * h;
    const FilterOutput y = f.update(std::sin(w * (hold == InputHold::kFirstOrder ? t : t - h)));
    if (t < 1.0) continue;
    const std::complex<double> z = hjw * std::exp(jw * t);
    const double ref[3] = {z.imag(), (jw * z).imag(), (jw * jw * z).imag()};
    const double got[3] = {y.value, y.first_derivative, y.second_derivative};
    for (int i = 0; i < 3; ++i) {
      worst[i] = std::max(worst[i], std::abs(got[i] - ref[i]) / (std::abs(hjw) * std::pow(w, i)));
    }
  }
  return worst;
}
}  // namespace

TEST(StateVariableFilter, DerivativesOfASineMatchTheFrequencyResponse) {
  // All three outputs converge to the continuous filter's: the first-order hold at O(h²)
  // (a smooth input's linear interpolation), the zero-order hold at O(h) (its half-sample
  // lag, ω h / 2 ≈ 3.8e-3 here), which is why smooth signals use kFirstOrder.
  const double w = 2 * kPi * 3.0;
  const auto foh = worst_sine_error(InputHold::kFirstOrder, kH, w);
  const auto foh_half = worst_sine_error(InputHold::kFirstOrder, kH / 2, w);
  const auto zoh = worst_sine_error(InputHold::kZeroOrder, kH, w);
  const auto zoh_half = worst_sine_error(InputHold::kZeroOrder, kH / 2, w);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(foh[i], 1e-4) << i;
    EXPECT_NEAR(foh[i] / foh_half[i], 4.0, 0.5) << i;
  }
  for (int i = 0; i < 2; ++i) {  // ẍ_f of a held input is the left limit: not comparable
    EXPECT_GT(zoh[i], 0.5 * w * kH / 2) << i;
    EXPECT_LT(zoh[i], 2.0 * w * kH / 2) << i;
    EXPECT_NEAR(zoh[i] / zoh_half[i], 2.0, 0.25) << i;
  }
}

TEST(StateVariableFilter, TransitionIsTheMatrixExponential) {
  // e^{Ah} for A = [0 1; -2400 -110] with eigenvalues -30, -80:
  // e^{Ah} = (e^{-30h}(A + 80 I) - e^{-80h}(A + 30 I)) / 50.
  for (double h : {1e-4, 4e-4, 1e-3, 1e-2}) {
    const StateVariableFilter f(kHf, h, InputHold::kZeroOrder);
    Eigen::Matrix2d a;
    a << 0, 1, -2400, -110;
    const Eigen::Matrix2d i = Eigen::Matrix2d::Identity();
    const Eigen::Matrix2d expected = (std::exp(-30 * h) * (a + 80 * i) - std::exp(-80 * h) * (a + 30 * i)) / 50;
    EXPECT_LT((f.transition() - expected).cwiseAbs().maxCoeff(), 1e-13) << "h = " << h;
  }
}

TEST(StateVariableFilter, RejectsAnUnstableOrBadFilter) {
  EXPECT_THROW(StateVariableFilter({0.0, 110.0}, kH, InputHold::kZeroOrder), std::invalid_argument);
  EXPECT_THROW(StateVariableFilter({2400.0, 0.0}, kH, InputHold::kZeroOrder), std::invalid_argument);
  EXPECT_THROW(StateVariableFilter({2400.0, -110.0}, kH, InputHold::kZeroOrder), std::invalid_argument);
  EXPECT_THROW(StateVariableFilter(kHf, 0.0, InputHold::kZeroOrder), std::invalid_argument);
  EXPECT_THROW(StateVariableFilter(kHf, std::nan(""), InputHold::kFirstOrder), std::invalid_argument);
}
