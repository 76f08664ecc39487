// Gradient ILC: the adjoint pass equals the dense lifted G^T e (to 1e-9), a hand case, and
// the law on the dense model.
#include "learning/gradient_ilc.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "learning/lifted_model.hpp"

using namespace iterum::learning;

namespace {
// A lightly damped second-order discrete plant with a one-sample delay: three states.
void model(Eigen::MatrixXd& A, Eigen::VectorXd& B, Eigen::RowVectorXd& C) {
  A.resize(3, 3);
  A << 1.6, -0.8, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0;
  B = Eigen::Vector3d(1.0, 0.0, 0.0);
  C.resize(3);
  C << 0.0, 0.1, 0.05;  // y = 0.1 x2 + 0.05 x3: first response two samples after u (r = 2)
}
}  // namespace

TEST(GradientIlc, TheAdjointPassIsTheLiftedTransposeTo1e9) {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  model(A, B, C);
  const int r = 2, n = 300;
  LiftedModelOptions o;
  o.relative_degree = r;
  const auto lifted = LiftedModel::time_invariant(A, Eigen::MatrixXd(B), Eigen::MatrixXd(C), Eigen::MatrixXd::Zero(1, 1), n, o);
  GradientIlc g(A, B, C, r, 0.3, n);
  Eigen::VectorXd e(n), fast(n);
  for (int k = 0; k < n; ++k) e[k] = std::sin(0.05 * k) + 0.3 * std::cos(0.7 * k);
  ASSERT_EQ(g.apply_transpose(e, fast), UpdateStatus::kOk);
  const Eigen::VectorXd dense = lifted.G().transpose() * e;
  EXPECT_LT((fast - dense).cwiseAbs().maxCoeff(), 1e-9 * dense.cwiseAbs().maxCoeff());
  Eigen::VectorXd u = Eigen::VectorXd::Constant(n, 0.5), next(n);
  ASSERT_EQ(g.update(u, e, next), UpdateStatus::kOk);
  EXPECT_LT((next - (u + 0.3 * dense)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(GradientIlc, HandCaseOfAPureDelay) {
  // x+ = u, y = x: g = [0, 1, 0, ...], r = 1, G = I on the window: G^T e = e.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(1, 1);
  Eigen::VectorXd B = Eigen::VectorXd::Ones(1);
  Eigen::RowVectorXd C = Eigen::RowVectorXd::Ones(1);
  GradientIlc g(A, B, C, 1, 0.5, 4);
  Eigen::VectorXd e(4), out(4);
  e << 1, -2, 3, 0.25;
  ASSERT_EQ(g.apply_transpose(e, out), UpdateStatus::kOk);
  EXPECT_EQ(out, e);
}

TEST(GradientIlc, ConvergesMonotonicallyBelowTwoOverSigmaSquared) {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  model(A, B, C);
  const int r = 2, n = 200;
  LiftedModelOptions o;
  o.relative_degree = r;
  const auto lifted = LiftedModel::time_invariant(A, Eigen::MatrixXd(B), Eigen::MatrixXd(C), Eigen::MatrixXd::Zero(1, 1), n, o);
  const double sigma = lifted.G().operatorNorm();
  GradientIlc g(A, B, C, r, 1.0 / (sigma * sigma), n);
  Eigen::VectorXd ref(n), u = Eigen::VectorXd::Zero(n), next(n);
  for (int k = 0; k < n; ++k) ref[k] = std::sin(0.03 * k);
  double before = ref.norm();
  for (int i = 0; i < 30; ++i) {
    const Eigen::VectorXd e = ref - lifted.G() * u;
    EXPECT_LE(e.norm(), before * (1 + 1e-12)) << i;
    before = e.norm();
    ASSERT_EQ(g.update(u, e, next), UpdateStatus::kOk);
    u = next;
  }
  EXPECT_LT(before, 0.2 * ref.norm());
}

TEST(GradientIlc, RefusesWhatDoesNotFit) {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  model(A, B, C);
  EXPECT_THROW(GradientIlc(A, B, C, 0, 0.1, 10), std::invalid_argument);
  EXPECT_THROW(GradientIlc(A, B, C, 2, -0.1, 10), std::invalid_argument);
  EXPECT_THROW(GradientIlc(A, Eigen::VectorXd::Ones(2), C, 2, 0.1, 10), std::invalid_argument);
  GradientIlc g(A, B, C, 2, 0.1, 10);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(10), out(9);
  EXPECT_EQ(g.apply_transpose(e, out), UpdateStatus::kSizeMismatch);
}

TEST(GradientIlc, TheMarkovFormEqualsTheAdjointPass) {
  // A feedback loop's reference response is known only by its samples: the correlation with
  // g must give the adjoint's G^T e.
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  model(A, B, C);
  const int r = 2, n = 200;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n + r);
  Eigen::VectorXd x = B;  // g[m] = C A^{m-1} B
  for (int m = 1; m < g.size(); ++m, x = A * x) g[m] = C.dot(x);
  GradientIlc adjoint(A, B, C, r, 0.3, n), markov(g, r, 0.3, n);
  Eigen::VectorXd e(n), a(n), b(n);
  for (int k = 0; k < n; ++k) e[k] = std::cos(0.11 * k) - 0.2 * std::sin(0.9 * k);
  ASSERT_EQ(adjoint.apply_transpose(e, a), UpdateStatus::kOk);
  ASSERT_EQ(markov.apply_transpose(e, b), UpdateStatus::kOk);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12 * a.cwiseAbs().maxCoeff());
  EXPECT_THROW(GradientIlc(Eigen::VectorXd::Zero(2), 2, 0.3, n), std::invalid_argument);  // g ends before r
}
