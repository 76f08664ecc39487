#include "learning/p_type_ilc.hpp"

#include <gtest/gtest.h>

#include <limits>

using iterum::learning::PTypeIlc;
using iterum::learning::UpdateStatus;

TEST(PTypeIlc, EquationThreeEightByHand) {
  const PTypeIlc ilc(0.15, 1);
  Eigen::VectorXd applied(4), error(4), next(4);
  applied << 1, 2, 3, 4;
  error << 10, 20, 30, 40;
  ASSERT_EQ(ilc.update(applied, error, next), UpdateStatus::kOk);
  // x_{i+1}(t) = x_i(t) + K e_i(t+1); the last sample reads the last error.
  EXPECT_DOUBLE_EQ(next[0], 1 + 0.15 * 20);
  EXPECT_DOUBLE_EQ(next[1], 2 + 0.15 * 30);
  EXPECT_DOUBLE_EQ(next[2], 3 + 0.15 * 40);
  EXPECT_DOUBLE_EQ(next[3], 4 + 0.15 * 40);
}

TEST(PTypeIlc, ZeroShiftAndRejections) {
  const PTypeIlc ilc(0.5, 0);
  Eigen::VectorXd applied = Eigen::VectorXd::Zero(3), error(3), next(3);
  error << 2, 4, 6;
  ASSERT_EQ(ilc.update(applied, error, next), UpdateStatus::kOk);
  EXPECT_DOUBLE_EQ(next[1], 2.0);
  Eigen::VectorXd shorter(2);
  EXPECT_EQ(ilc.update(applied, error, shorter), UpdateStatus::kSizeMismatch);
  error[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ilc.update(applied, error, next), UpdateStatus::kNonFinite);
  EXPECT_THROW(PTypeIlc(0.1, -1), std::invalid_argument);
}

TEST(PTypeIlc, ConvergesOnAFirstOrderLoop) {
  // y(t+1) = 0.5 y(t) + 0.5 r(t): learning r drives e = x_d - y to zero when |1 - K g1| < 1.
  const int n = 50;
  Eigen::VectorXd xd = Eigen::VectorXd::LinSpaced(n, 0, 1), off = Eigen::VectorXd::Zero(n), next(n), e(n);
  const PTypeIlc ilc(0.8, 1);
  double first = 0, last = 0;
  for (int it = 0; it < 60; ++it) {
    double y = 0;
    for (int t = 0; t < n; ++t) {
      e[t] = xd[t] - y;
      y = 0.5 * y + 0.5 * (xd[t] + off[t]);
    }
    (it == 0 ? first : last) = e.norm();
    ASSERT_EQ(ilc.update(off, e, next), UpdateStatus::kOk);
    off = next;
  }
  EXPECT_LT(last, 1e-6 * first + 1e-12);  // e[0] = 0 for every trial (y(0) = x_d(0))
}
