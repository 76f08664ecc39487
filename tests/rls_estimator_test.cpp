#include "learning/rls_estimator.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using iterum::learning::RlsEstimator;
using iterum::learning::RlsStatus;

TEST(RlsEstimator, OneStepByHandWithTwoParameters) {
  // θ̂(0) = [1 -1], P(0) = diag(2, 1), φ = [1 2], y = 3.
  // Pφ = [2 2], 1 + φᵀPφ = 7, K = [2/7 2/7]            (2.22)
  // y - φᵀθ̂(0) = 3 - (1 - 2) = 4, θ̂ = [1 + 8/7, -1 + 8/7]  (2.21)
  // P = P(0) - K (Pφ)ᵀ = [2 - 4/7, -4/7; -4/7, 1 - 4/7]    (2.23)
  RlsEstimator<2> rls(Eigen::Vector2d(1.0, -1.0), Eigen::Vector2d(2.0, 1.0).asDiagonal().toDenseMatrix());
  ASSERT_EQ(rls.update(Eigen::Vector2d(1.0, 2.0), 3.0), RlsStatus::kOk);
  EXPECT_NEAR(rls.estimate()(0), 15.0 / 7.0, 1e-15);
  EXPECT_NEAR(rls.estimate()(1), 1.0 / 7.0, 1e-15);
  EXPECT_NEAR(rls.covariance()(0, 0), 10.0 / 7.0, 1e-15);
  EXPECT_NEAR(rls.covariance()(0, 1), -4.0 / 7.0, 1e-15);
  EXPECT_NEAR(rls.covariance()(1, 0), -4.0 / 7.0, 1e-15);
  EXPECT_NEAR(rls.covariance()(1, 1), 3.0 / 7.0, 1e-15);
  EXPECT_DOUBLE_EQ(rls.last_prediction_error(), 4.0);
  rls.reset();
  EXPECT_EQ(rls.estimate(), Eigen::Vector2d(1.0, -1.0));
  EXPECT_DOUBLE_EQ(rls.covariance()(0, 0), 2.0);
}

TEST(RlsEstimator, EqualsTheRegularisedBatchLeastSquares) {
  // RLS is exactly argmin (θ-θ0)ᵀP0⁻¹(θ-θ0) + Σ(y - φᵀθ)²: compare after 20 noisy steps.
  using V = Eigen::Vector3d;
  using M = Eigen::Matrix3d;
  const V theta0(0.5, 1.0, -0.2);
  const M p0 = Eigen::Vector3d(10.0, 3.0, 1.0).asDiagonal();
  RlsEstimator<3> rls(theta0, p0);
  M info = p0.inverse();
  V rhs = info * theta0;
  for (int k = 0; k < 20; ++k) {
    const V phi(std::sin(0.7 * k), std::cos(0.3 * k), 1.0);
    const double y = phi.dot(V(2.0, -1.0, 0.3)) + 0.01 * std::sin(13.0 * k);
    ASSERT_EQ(rls.update(phi, y), RlsStatus::kOk);
    info += phi * phi.transpose();
    rhs += phi * y;
  }
  const V batch = info.ldlt().solve(rhs);
  EXPECT_LT((rls.estimate() - batch).norm(), 1e-12);
  EXPECT_LT((rls.covariance() - info.inverse()).norm(), 1e-12);
}

TEST(RlsEstimator, ConvergesOnNoiseFreeDataWithALargeP0) {
  const Eigen::Vector4d truth(176.2566, 1.433, 1.481, -0.3);
  RlsEstimator<4> rls(Eigen::Vector4d(0, 1, 0, 0), 1e8 * Eigen::Matrix4d::Identity());
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector4d phi(-0.1 * std::sin(0.05 * k), 10.0 + 3.0 * std::cos(0.11 * k), -std::sin(0.3 * k),
                              -std::cos(0.3 * k));
    ASSERT_EQ(rls.update(phi, phi.dot(truth)), RlsStatus::kOk);
  }
  EXPECT_LT((rls.estimate() - truth).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(RlsEstimator, NonFiniteInputChangesNothing) {
  RlsEstimator<2> rls(Eigen::Vector2d(1.0, 2.0), Eigen::Matrix2d::Identity());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(rls.update(Eigen::Vector2d(nan, 1.0), 1.0), RlsStatus::kNonFiniteInput);
  EXPECT_EQ(rls.update(Eigen::Vector2d(1.0, 1.0), std::numeric_limits<double>::infinity()), RlsStatus::kNonFiniteInput);
  EXPECT_EQ(rls.estimate(), Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(rls.covariance(), Eigen::Matrix2d::Identity());
}

TEST(RlsEstimator, ReportsLossOfPositiveDefiniteness) {
  // P(0) = diag(1e16, 1), φ = [1 0]: 1 + φᵀPφ rounds to 1e16, so K = 1 and the new P11 is
  // exactly 0 instead of 1e16/(1 + 1e16) ≈ 1. The step is refused and nothing changes.
  RlsEstimator<2> rls(Eigen::Vector2d::Zero(), Eigen::Vector2d(1e16, 1.0).asDiagonal().toDenseMatrix());
  EXPECT_EQ(rls.update(Eigen::Vector2d(1.0, 0.0), 5.0), RlsStatus::kLostPositiveDefiniteness);
  EXPECT_EQ(rls.estimate(), Eigen::Vector2d::Zero());
  EXPECT_DOUBLE_EQ(rls.covariance()(0, 0), 1e16);
  // A well-conditioned step afterwards still works.
  EXPECT_EQ(rls.update(Eigen::Vector2d(0.0, 1.0), 5.0), RlsStatus::kOk);
  EXPECT_NEAR(rls.estimate()(1), 2.5, 1e-15);  // P22 = 1: K = 1/2
}

TEST(RlsEstimator, RejectsABadInitialCovarianceOrEstimate) {
  using R = RlsEstimator<2>;
  const Eigen::Vector2d z = Eigen::Vector2d::Zero();
  EXPECT_THROW(R(z, Eigen::Matrix2d::Zero()), std::invalid_argument);
  EXPECT_THROW(R(z, -Eigen::Matrix2d::Identity()), std::invalid_argument);
  Eigen::Matrix2d asym = Eigen::Matrix2d::Identity();
  asym(0, 1) = 0.5;
  EXPECT_THROW(R(z, asym), std::invalid_argument);
  Eigen::Matrix2d indefinite;
  indefinite << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3 and -1
  EXPECT_THROW(R(z, indefinite), std::invalid_argument);
  EXPECT_THROW(R(Eigen::Vector2d(std::nan(""), 0.0), Eigen::Matrix2d::Identity()), std::invalid_argument);
  EXPECT_NO_THROW(R(z, 1e5 * Eigen::Matrix2d::Identity()));
}
