#include "learning/cross_coupled_ilc.hpp"

#include <gtest/gtest.h>

using iterum::learning::CrossCoupling;
using iterum::learning::FilteredIlc;
using iterum::learning::UpdateStatus;

TEST(CrossCoupling, PullsTheAxesTogetherOnTheSkew) {
  CrossCoupling c({0.5, 0.0, 1}, {}, 1e-3);
  Eigen::VectorXd e1(3), e2(3), u1(3), u2(3);
  e1 << 1, 2, 3;
  e2 << 0, 1, 1;  // skew 1, 1, 2
  u1 << 10, 10, 10;
  u2 << -1, 0, 1;
  ASSERT_EQ(c.update(e1, e2, u1, u2), UpdateStatus::kOk);
  // c_k = 0.5 skew(k + 1), the last sample's own at the end: 0.5, 1, 1
  EXPECT_DOUBLE_EQ(u1[0], 10.5);
  EXPECT_DOUBLE_EQ(u1[1], 11.0);
  EXPECT_DOUBLE_EQ(u1[2], 11.0);
  EXPECT_DOUBLE_EQ(u2[0], -1.5);
  EXPECT_DOUBLE_EQ(u2[1], -1.0);
  EXPECT_DOUBLE_EQ(u2[2], 0.0);
}

TEST(CrossCoupling, AlignedAxesGetNothingAndTheSumIsUntouched) {
  CrossCoupling c({0.8, 0.0, 2}, {2, 50.0}, 1e-3);
  const int n = 400;
  Eigen::VectorXd e = Eigen::VectorXd::LinSpaced(n, -1, 1).array().sin();
  Eigen::VectorXd u1 = Eigen::VectorXd::Constant(n, 3.0), u2 = Eigen::VectorXd::Constant(n, -2.0);
  ASSERT_EQ(c.update(e, e, u1, u2), UpdateStatus::kOk);
  EXPECT_EQ(u1, Eigen::VectorXd::Constant(n, 3.0));
  EXPECT_EQ(u2, Eigen::VectorXd::Constant(n, -2.0));
  // With a skew, u1 + u2 stays: the coupling moves the axes apart or together only.
  Eigen::VectorXd e2 = 0.3 * e;
  ASSERT_EQ(c.update(e, e2, u1, u2), UpdateStatus::kOk);
  EXPECT_NEAR((u1 + u2 - Eigen::VectorXd::Constant(n, 1.0)).cwiseAbs().maxCoeff(), 0.0, 1e-15);
  // and the correction is the filtered ILC from zero on the skew: Q_c (L_c (e1 - e2))
  FilteredIlc f({0.8, 0.0, 2}, {2, 50.0}, 1e-3);
  Eigen::VectorXd expected(n);
  ASSERT_EQ(f.update(Eigen::VectorXd::Zero(n), e - e2, expected), UpdateStatus::kOk);
  EXPECT_NEAR((u1 - Eigen::VectorXd::Constant(n, 3.0) - expected).cwiseAbs().maxCoeff(), 0.0, 1e-15);
  EXPECT_GT(expected.cwiseAbs().maxCoeff(), 0.1);
}

TEST(CrossCoupling, RefusesWrongSizesAndNonFinite) {
  CrossCoupling c({0.5, 0.0, 1}, {}, 1e-3);
  Eigen::VectorXd a = Eigen::VectorXd::Ones(4), b = Eigen::VectorXd::Ones(3), u = Eigen::VectorXd::Zero(4),
                  v = Eigen::VectorXd::Zero(4);
  EXPECT_EQ(c.update(a, b, u, v), UpdateStatus::kSizeMismatch);
  a[1] = std::nan("");
  EXPECT_EQ(c.update(a, Eigen::VectorXd::Ones(4), u, v), UpdateStatus::kNonFinite);
  EXPECT_EQ(u, Eigen::VectorXd::Zero(4));  // nothing applied
  EXPECT_THROW(CrossCoupling({0.5, 0.0, -1}, {}, 1e-3), std::invalid_argument);
}
