// Norm-optimal ILC: the causal (Riccati) solve equals the dense lifted solve of
// (q G'G + (r + s) I) du = q G'e - s u to 1e-9 relative, hand cases, monotonic decrease on
// the exact model, the biased fixed point with s > 0, and what is refused.
#include "learning/norm_optimal_ilc.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <limits>

#include "learning/lifted_model.hpp"

using namespace iterum::learning;

namespace {

struct Siso {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  int r = 1;
  const char* what = "";
};

std::vector<Siso> models() {
  std::vector<Siso> m(3);
  m[0].A = Eigen::MatrixXd::Constant(1, 1, 0.9);  // first order, y = x
  m[0].B = Eigen::VectorXd::Constant(1, 0.1);
  m[0].C = Eigen::RowVectorXd::Ones(1);
  m[0].what = "first order";
  m[1].A.resize(2, 2);  // lightly damped second order, y(t+1) moved by u(t)
  m[1].A << 1.6, -0.8, 1.0, 0.0;
  m[1].B = Eigen::Vector2d(1.0, 0.0);
  m[1].C.resize(2);
  m[1].C << 0.1, 0.05;
  m[1].what = "second order";
  m[2].A.resize(3, 3);  // the same with a one-sample delay: relative degree 2
  m[2].A << 1.6, -0.8, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0;
  m[2].B = Eigen::Vector3d(1.0, 0.0, 0.0);
  m[2].C.resize(3);
  m[2].C << 0.0, 0.1, 0.05;
  m[2].r = 2;
  m[2].what = "relative degree 2";
  return m;
}

Eigen::MatrixXd dense_G(const Siso& m, int n) {
  LiftedModelOptions o;
  o.relative_degree = m.r;
  return LiftedModel::time_invariant(m.A, Eigen::MatrixXd(m.B), Eigen::MatrixXd(m.C), Eigen::MatrixXd::Zero(1, 1), n, o)
      .G();
}

// (NO-1) solved densely: u + (q G'G + (r + s) I)^-1 (q G'e - s u).
Eigen::VectorXd dense_next(const Eigen::MatrixXd& G, double q, double r, double s, const Eigen::VectorXd& u,
                           const Eigen::VectorXd& e) {
  const Eigen::Index n = G.cols();
  const Eigen::MatrixXd M = q * G.transpose() * G + (r + s) * Eigen::MatrixXd::Identity(n, n);
  return u + M.llt().solve(q * G.transpose() * e - s * u);
}

double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

}  // namespace

TEST(NormOptimalIlc, TheCausalSolveIsTheDenseLiftedSolveTo1e9) {
  const int n = 150;
  for (const Siso& m : models()) {
    const Eigen::MatrixXd G = dense_G(m, n);
    for (const double s : {0.0, 0.3}) {
      const double q = 2.0, r = 0.05;
      const NormOptimalIlc ilc(m.A, m.B, m.C, m.r, q, r, s, n);
      Eigen::VectorXd e(n), u(n), next(n);
      for (int k = 0; k < n; ++k) {
        e[k] = std::sin(0.05 * k) + 0.3 * std::cos(0.7 * k);
        u[k] = 0.5 + 0.2 * std::sin(0.11 * k);
      }
      ASSERT_EQ(ilc.update(u, e, next), UpdateStatus::kOk);
      EXPECT_LT(relative_difference(next - u, dense_next(G, q, r, s, u, e) - u), 1e-9) << m.what << ", s = " << s;
    }
  }
}

TEST(NormOptimalIlc, HandCaseOfOneStateOverTwoSamples) {
  // x+ = 0.5 x + u, y = x: G = [1 0; 0.5 1]. q = r = 1, s = 0, u = 0, e = (1, 1):
  // (G'G + I) du = G'e is [2.25 0.5; 0.5 2] du = (1.5, 1): du = (10/17, 6/17).
  const Eigen::MatrixXd A = Eigen::MatrixXd::Constant(1, 1, 0.5);
  const Eigen::VectorXd B = Eigen::VectorXd::Ones(1);
  const Eigen::RowVectorXd C = Eigen::RowVectorXd::Ones(1);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2), e = Eigen::VectorXd::Ones(2), next(2);
  ASSERT_EQ(NormOptimalIlc(A, B, C, 1, 1.0, 1.0, 0.0, 2).update(u, e, next), UpdateStatus::kOk);
  EXPECT_NEAR(next[0], 10.0 / 17.0, 1e-14);
  EXPECT_NEAR(next[1], 6.0 / 17.0, 1e-14);
  // s = 1, u = (1, 0): [3.25 0.5; 0.5 3] du = (1.5 - 1, 1): du = (2/19, 6/19).
  u << 1.0, 0.0;
  ASSERT_EQ(NormOptimalIlc(A, B, C, 1, 1.0, 1.0, 1.0, 2).update(u, e, next), UpdateStatus::kOk);
  EXPECT_NEAR(next[0], 1.0 + 2.0 / 19.0, 1e-14);
  EXPECT_NEAR(next[1], 6.0 / 19.0, 1e-14);
}

TEST(NormOptimalIlc, TheErrorFallsEveryTrialOnTheExactModel) {
  const int n = 120;
  for (const Siso& m : models()) {
    const Eigen::MatrixXd G = dense_G(m, n);
    for (const double r : {1e-3, 1.0, 100.0}) {  // monotonic for any r > 0 (s = 0)
      const NormOptimalIlc ilc(m.A, m.B, m.C, m.r, 1.0, r, 0.0, n);
      Eigen::VectorXd yd(n), u = Eigen::VectorXd::Zero(n), next(n);
      for (int k = 0; k < n; ++k) yd[k] = k < 10 ? 0.0 : 1.0;
      double last = yd.norm();
      for (int trial = 0; trial < 30; ++trial) {
        const Eigen::VectorXd e = yd - G * u;
        EXPECT_LE(e.norm(), last * (1.0 + 1e-12) + 1e-13 * yd.norm()) <<  // (rounding near 0)
             m.what << ", r = " << r << ", trial " << trial;
        last = e.norm();
        ASSERT_EQ(ilc.update(u, e, next), UpdateStatus::kOk);
        u = next;
      }
      if (r == 1e-3) EXPECT_LT(last, 0.05 * yd.norm()) << m.what;  // and fast when r is small
    }
  }
}

TEST(NormOptimalIlc, WithAnInputWeightTheFixedPointIsTheBiasedOne) {
  // s > 0: u* = (q G'G + s I)^-1 q G' y_d, where q G'e* = s u* (du = 0), not e = 0.
  const int n = 60;
  const Siso m = models()[1];
  const Eigen::MatrixXd G = dense_G(m, n);
  const double q = 1.0, r = 0.1, s = 0.02;
  const NormOptimalIlc ilc(m.A, m.B, m.C, m.r, q, r, s, n);
  Eigen::VectorXd yd(n), u = Eigen::VectorXd::Zero(n), next(n);
  for (int k = 0; k < n; ++k) yd[k] = std::sin(0.1 * k);
  for (int trial = 0; trial < 400; ++trial) {
    ASSERT_EQ(ilc.update(u, yd - G * u, next), UpdateStatus::kOk);
    u = next;
  }
  const Eigen::MatrixXd M = q * G.transpose() * G + s * Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd expected = M.llt().solve(q * G.transpose() * yd);
  EXPECT_LT(relative_difference(u, expected), 1e-9);
  EXPECT_GT((yd - G * u).norm(), 1e-3 * yd.norm());  // biased: the error does not vanish
}

TEST(NormOptimalIlc, RefusesWhatDoesNotFit) {
  const Siso m = models()[2];
  EXPECT_THROW(NormOptimalIlc(m.A, m.B, m.C, 0, 1, 1, 0, 10), std::invalid_argument);
  EXPECT_THROW(NormOptimalIlc(m.A, m.B, m.C, 1, 1, 1, 0, 10), std::invalid_argument);  // g[1] = 0: r_d is 2
  EXPECT_THROW(NormOptimalIlc(m.A, m.B, m.C, 2, 0, 1, 0, 10), std::invalid_argument);
  EXPECT_THROW(NormOptimalIlc(m.A, m.B, m.C, 2, 1, 0, 0, 10), std::invalid_argument);
  EXPECT_THROW(NormOptimalIlc(m.A, m.B, m.C, 2, 1, 1, -1, 10), std::invalid_argument);
  EXPECT_THROW(NormOptimalIlc(m.A, m.B, m.C, 2, 1, std::numeric_limits<double>::infinity(), 0, 10),
               std::invalid_argument);
  EXPECT_THROW(NormOptimalIlc(m.A, Eigen::VectorXd::Ones(2), m.C, 2, 1, 1, 0, 10), std::invalid_argument);
  EXPECT_THROW(NormOptimalIlc(m.A, m.B, m.C, 2, 1, 1, 0, 0), std::invalid_argument);
  const NormOptimalIlc ilc(m.A, m.B, m.C, 2, 1, 1, 0, 10);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(10), e = Eigen::VectorXd::Ones(10), next(10), shorter(9);
  EXPECT_EQ(ilc.update(u, e, shorter), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(ilc.update(shorter, e, next), UpdateStatus::kSizeMismatch);
  e[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ilc.update(u, e, next), UpdateStatus::kNonFinite);
}
