// The Q-filter: Butterworth sections against hand-computed coefficients, zero phase, unit
// DC gain and the edge handling.
#include "learning/zero_phase_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>

using iterum::learning::ZeroPhaseLowPass;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(ZeroPhaseLowPass, FirstOrderAtAQuarterOfTheSampleRateIsTheTwoTapAverage) {
  // tan(pi/4) = 1: the bilinear pole lands at z = 0, H = (1 + z^-1) / 2.
  const ZeroPhaseLowPass q(1, 250.0, 1e-3);
  ASSERT_EQ(q.sections().size(), 1u);
  EXPECT_NEAR(q.sections()[0].b0, 0.5, 1e-15);
  EXPECT_NEAR(q.sections()[0].b1, 0.5, 1e-15);
  EXPECT_NEAR(q.sections()[0].a1, 0.0, 1e-15);
}

TEST(ZeroPhaseLowPass, SecondOrderAtAQuarterOfTheSampleRateMatchesTheHandDesign) {
  // Prototype poles e^{±j3pi/4}; bilinear with k = 1: z = ±j(sqrt2 - 1), so a = [1, 0, 3 - 2 sqrt2]
  // and b = (1 + a2)/4 [1, 2, 1] (scipy.signal.butter(2, 0.5) gives the same).
  const ZeroPhaseLowPass q(2, 250.0, 1e-3);
  ASSERT_EQ(q.sections().size(), 1u);
  const auto& s = q.sections()[0];
  EXPECT_NEAR(s.a1, 0.0, 1e-15);
  EXPECT_NEAR(s.a2, 3.0 - 2.0 * std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(s.b0, 0.2928932188134524, 1e-15);
  EXPECT_NEAR(s.b1, 0.5857864376269049, 1e-15);
}

TEST(ZeroPhaseLowPass, GainIsOneAtDcAndAHalfAtTheCutoffForEveryOrder) {
  for (int order = 1; order <= 8; ++order) {
    const ZeroPhaseLowPass q(order, 20.0, 1e-3);
    EXPECT_EQ(q.sections().size(), static_cast<std::size_t>((order + 1) / 2));
    EXPECT_NEAR(q.zero_phase_gain(0.0), 1.0, 1e-12) << order;
    EXPECT_NEAR(q.zero_phase_gain(2 * kPi * 20.0), 0.5, 1e-9) << order;  // |H| = 1/sqrt2 at the cutoff
    // Butterworth through the bilinear map: |H|^2 = 1 / (1 + (tan(pi f h) / tan(pi fc h))^(2n)).
    for (const double f : {5.0, 60.0, 200.0, 450.0}) {
      const double r = std::tan(kPi * f * 1e-3) / std::tan(kPi * 20.0 * 1e-3);
      EXPECT_NEAR(q.zero_phase_gain(2 * kPi * f), 1.0 / (1.0 + std::pow(r, 2 * order)), 1e-12) << order << " " << f;
    }
  }
}

TEST(ZeroPhaseLowPass, AConstantPassesExactlyAndAPulseStaysSymmetric) {
  ZeroPhaseLowPass q(4, 10.0, 1e-3);
  Eigen::VectorXd c = Eigen::VectorXd::Constant(500, 3.25), y(500);
  q.apply(c, y);
  EXPECT_LT((y - c).cwiseAbs().maxCoeff(), 1e-12);  // the ends are not pulled to zero
  Eigen::VectorXd pulse = Eigen::VectorXd::Zero(1001);
  pulse[500] = 1.0;
  Eigen::VectorXd p(1001);
  q.apply(pulse, p);
  Eigen::Index peak = 0;
  p.maxCoeff(&peak);
  EXPECT_EQ(peak, 500);  // zero phase: no delay
  for (int k = 1; k < 200; ++k) EXPECT_NEAR(p[500 - k], p[500 + k], 1e-10) << k;  // rounding only
}

TEST(ZeroPhaseLowPass, SinusoidsPassOrAreStoppedByTheSquaredMagnitude) {
  ZeroPhaseLowPass q(2, 20.0, 1e-3);
  const int n = 4000;
  for (const double f : {2.0, 20.0, 150.0}) {
    Eigen::VectorXd x(n), y(n);
    for (int k = 0; k < n; ++k) x[k] = std::sin(2 * kPi * f * k * 1e-3);
    q.apply(x, y);
    // Away from the edges the output is the input scaled by |H|^2, in phase.
    const double g = q.zero_phase_gain(2 * kPi * f);
    for (int k = 1000; k < 3000; k += 37) EXPECT_NEAR(y[k], g * x[k], 2e-3) << f;
  }
}

TEST(ZeroPhaseLowPass, ShortSignalsAndWrongSizes) {
  ZeroPhaseLowPass q(3, 10.0, 1e-3);
  Eigen::VectorXd one = Eigen::VectorXd::Constant(1, 2.0), y1(1);
  q.apply(one, y1);
  EXPECT_NEAR(y1[0], 2.0, 1e-12);
  Eigen::VectorXd five = Eigen::VectorXd::Constant(5, -1.0), y5(5);
  q.apply(five, y5);
  EXPECT_LT((y5 - five).cwiseAbs().maxCoeff(), 1e-12);
  Eigen::VectorXd wrong(4);
  EXPECT_THROW(q.apply(five, wrong), std::invalid_argument);
  EXPECT_THROW(ZeroPhaseLowPass(0, 10.0, 1e-3), std::invalid_argument);
  EXPECT_THROW(ZeroPhaseLowPass(2, 500.0, 1e-3), std::invalid_argument);  // at Nyquist
  EXPECT_THROW(ZeroPhaseLowPass(2, -1.0, 1e-3), std::invalid_argument);
}
