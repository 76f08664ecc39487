#include "learning/nonlinear_equivalent.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using iterum::learning::equivalent_feedforward_V;
using iterum::learning::equivalent_term_regressors;
using iterum::learning::EquivalentTerms;
using iterum::learning::fit_nonlinear_equivalent;
using iterum::learning::PidAutotuner;
using iterum::learning::PidAutotunerConfig;
using iterum::learning::PidController;
using iterum::learning::PidFitStatus;
using iterum::learning::PidTheta;

namespace {

constexpr double kPi = 3.141592653589793;

// A trial like chapter 4's: x_d = A (1 - cos(2π t / T)) (one reversal at T/2), an error e
// that is no multiple of any regressor, and the Δu that a controller of exactly the
// equivalent's form produces from them.
struct Case {
  double h = 1e-3;
  Eigen::Index n = 4001;
  Eigen::VectorXd x_d, v_d, e_um, delta_u;
};

Case make_case(const PidTheta& pid, const EquivalentTerms& terms, const Eigen::VectorXd& c) {
  Case s;
  s.x_d.resize(s.n);
  s.v_d.resize(s.n);
  s.e_um.resize(s.n);
  const double a = 0.0425, period = 4.0;
  for (Eigen::Index k = 0; k < s.n; ++k) {
    const double t = static_cast<double>(k) * s.h;
    s.x_d[k] = a * (1 - std::cos(2 * kPi * t / period));
    s.v_d[k] = a * 2 * kPi / period * std::sin(2 * kPi * t / period);
    s.e_um[k] = 0.8 * std::sin(2 * kPi * t / period + 0.3) + 0.2 * std::cos(2 * kPi * 3.7 * t) + 0.05 * t;
  }
  PidController p(pid, s.h);  // the controller's own PID (on e = (x_d - x) in µm; x_d = e/1e6, x = 0)
  const Eigen::VectorXd ff = equivalent_feedforward_V(terms, c, s.x_d, s.v_d);
  s.delta_u.resize(s.n);
  for (Eigen::Index k = 0; k < s.n; ++k) s.delta_u[k] = p.update(s.e_um[k] * 1e-6, 0.0).voltage_V + ff[k];
  return s;
}

PidAutotuner tuner(double h) {
  PidAutotunerConfig c;
  c.sample_time_s = h;
  return PidAutotuner(c);
}

}  // namespace

TEST(NonlinearEquivalent, RegressorsAreSignAndRippleHarmonics) {
  EquivalentTerms t;
  t.ripple_harmonics = 2;
  t.ripple_period_m = 0.0712;
  Eigen::VectorXd phi(t.count());
  ASSERT_EQ(t.count(), 5);
  equivalent_term_regressors(t, 0.0712 / 8, -0.1, phi);  // 2π x/τ = π/4
  EXPECT_EQ(phi[0], -1.0);
  EXPECT_NEAR(phi[1], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(phi[2], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(phi[3], 1.0, 1e-15);  // sin(π/2)
  EXPECT_NEAR(phi[4], 0.0, 1e-15);
  equivalent_term_regressors(t, 0.0, 0.0, phi);
  EXPECT_EQ(phi[0], 0.0);  // at rest: no Coulomb compensation
  equivalent_term_regressors(t, 0.0, 0.2, phi);
  EXPECT_EQ(phi[0], 1.0);
  // u_nl = f_c sign(v) + a_1 sin + b_1 cos + ...: 0.37·1 + 0.1·0 + (-0.2)·1 + 0.05·0 + 0.01·1
  Eigen::VectorXd c(5);
  c << 0.37, 0.1, -0.2, 0.05, 0.01;
  const Eigen::VectorXd u = equivalent_feedforward_V(t, c, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 0.2));
  EXPECT_NEAR(u[0], 0.37 - 0.2 + 0.01, 1e-15);
}

TEST(NonlinearEquivalent, RecoversTheCoefficientsOfAnExactController) {
  const PidTheta pid{0.7436, 0.2612, 0.0031};
  EquivalentTerms t;
  t.ripple_harmonics = 2;
  t.ripple_period_m = 0.0712;
  Eigen::VectorXd c(5);
  c << 0.3704, -0.3704, 0.02, 0.015, -0.01;  // f_c = 3 N / 8.1 N/V; the ripple of (4.15) in V
  const Case s = make_case(pid, t, c);
  const auto r = fit_nonlinear_equivalent(tuner(s.h), t, s.e_um, s.delta_u, s.x_d, s.v_d, 0, s.n);
  ASSERT_EQ(r.status, PidFitStatus::kOk);
  EXPECT_NEAR(r.pid2.kp_V_per_um, pid.kp_V_per_um, 1e-9);
  EXPECT_NEAR(r.pid2.ki_V_per_um_s, pid.ki_V_per_um_s, 1e-9);
  EXPECT_NEAR(r.pid2.kd_V_s_per_um, pid.kd_V_s_per_um, 1e-9);
  ASSERT_EQ(r.coefficients_V.size(), 5);
  for (Eigen::Index j = 0; j < 5; ++j) EXPECT_NEAR(r.coefficients_V[j], c[j], 1e-9) << j;
  EXPECT_LT(r.residual_rms_V, 1e-9 * r.filtered_delta_u_rms_V);
  EXPECT_EQ(r.samples_used, s.n);

  // The linear fit on the same data cannot: the friction and ripple leak into the gains.
  const auto linear = tuner(s.h).fit(s.e_um, s.delta_u);
  ASSERT_EQ(linear.status, PidFitStatus::kOk);
  EXPECT_GT(linear.residual_rms_V, 1e-3 * linear.filtered_delta_u_rms_V);
  EXPECT_GT(std::abs(linear.pid2.kd_V_s_per_um - pid.kd_V_s_per_um), 1e-6);
}

TEST(NonlinearEquivalent, AWindowFitsOnlyItsSamples) {
  const PidTheta pid{0.5, 0.1, 0.002};
  EquivalentTerms t;
  t.ripple_period_m = 0.0712;
  Eigen::VectorXd c(3);
  c << 0.25, 0.1, -0.05;
  Case s = make_case(pid, t, c);
  // Spoil the samples after the window: a window fit never reads them.
  const Eigen::Index first = 100, count = 3000;
  s.delta_u.tail(s.n - first - count).setConstant(1e3);
  const auto r = fit_nonlinear_equivalent(tuner(s.h), t, s.e_um, s.delta_u, s.x_d, s.v_d, first, count);
  ASSERT_EQ(r.status, PidFitStatus::kOk);
  EXPECT_NEAR(r.pid2.kp_V_per_um, 0.5, 1e-9);
  for (Eigen::Index j = 0; j < 3; ++j) EXPECT_NEAR(r.coefficients_V[j], c[j], 1e-9) << j;
  EXPECT_EQ(r.samples_used, count);
}

TEST(NonlinearEquivalent, RefusesBadInput) {
  EquivalentTerms t;
  t.ripple_period_m = 0.0712;
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(100), one = Eigen::VectorXd::Ones(100);
  const auto tu = tuner(1e-3);
  EXPECT_EQ(fit_nonlinear_equivalent(tu, t, z, z.head(99), z, z, 0, 100).status, PidFitStatus::kSizeMismatch);
  EXPECT_EQ(fit_nonlinear_equivalent(tu, t, z, z, z, z, 50, 51).status, PidFitStatus::kEmptyWindow);
  Eigen::VectorXd bad = one;
  bad[3] = std::nan("");
  EXPECT_EQ(fit_nonlinear_equivalent(tu, t, one, one, bad, one, 0, 100).status, PidFitStatus::kNonFinite);
  // e ≡ 0: the PID columns vanish, nothing to fit them with.
  EXPECT_EQ(fit_nonlinear_equivalent(tu, t, z, one, z, one, 0, 100).status, PidFitStatus::kIllConditioned);
  EquivalentTerms no_pitch;
  EXPECT_THROW(fit_nonlinear_equivalent(tu, no_pitch, one, one, one, one, 0, 100), std::invalid_argument);
  EquivalentTerms negative;
  negative.ripple_harmonics = -1;
  EXPECT_THROW(equivalent_feedforward_V(negative, Eigen::VectorXd(), z, z), std::invalid_argument);
}
