// Model-free gradient ILC: on a linear map the two probes' difference is exactly beta H' e
// (any alpha), a hand case, monotonic convergence on an LTI example, descent on a mildly
// nonlinear map, and what it refuses.
#include "learning/model_free_ilc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace iterum::learning;

namespace {
// The lifted (lower-triangular Toeplitz) map of a lightly damped second-order system with a
// one-sample delay: H[i][j] = h[i - j], h[0] = 0.
Eigen::MatrixXd lifted(int n) {
  Eigen::VectorXd h = Eigen::VectorXd::Zero(n);
  double x1 = 0, x2 = 0;
  for (int k = 0; k < n; ++k) {  // x+ = [1.6 -0.8; 1 0] x + [1; 0] u, y = 0.1 x2, unit pulse at 0
    h[k] = 0.1 * x2;
    const double u = k == 0 ? 1.0 : 0.0;
    const double n1 = 1.6 * x1 - 0.8 * x2 + u;
    x2 = x1;
    x1 = n1;
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) H(i, j) = h[i - j];
  }
  return H;
}

// One ILC iteration on the plant y(a): the learning rollout, the two probes, the update.
template <class Plant>
Eigen::VectorXd iterate(const ModelFreeIlc& ilc, const Plant& y, const Eigen::VectorXd& r, const Eigen::VectorXd& a) {
  const Eigen::Index n = a.size();
  const Eigen::VectorXd e = r - y(a);
  Eigen::VectorXd p_mean(n), p_pert(n), next(n);
  EXPECT_EQ(ilc.mean_probe(a, p_mean), UpdateStatus::kOk);
  EXPECT_EQ(ilc.perturbed_probe(a, e, p_pert), UpdateStatus::kOk);
  const Eigen::VectorXd y_mean = y(p_mean), y_pert = y(p_pert);
  EXPECT_EQ(ilc.update(a, y_mean, y_pert, next), UpdateStatus::kOk);
  return next;
}
}  // namespace

TEST(ModelFreeIlc, OnALinearMapItIsTheGradientIlcTo1e9ForAnyAlpha) {
  const int n = 120;
  const Eigen::MatrixXd H = lifted(n);
  Eigen::VectorXd d(n), r(n), a(n);
  for (int k = 0; k < n; ++k) {
    d[k] = 0.2 * std::cos(0.1 * k);  // an initial-condition response: cancels in the difference
    r[k] = std::sin(0.05 * k);
    a[k] = 0.3 + 0.1 * std::sin(0.2 * k);
  }
  const auto y = [&](const Eigen::VectorXd& u) -> Eigen::VectorXd { return H * u + d; };
  for (double alpha : {1e-3, 0.5, 7.0}) {
    const ModelFreeIlc ilc(alpha, 0.4, n);
    const Eigen::VectorXd next = iterate(ilc, y, r, a);
    const Eigen::VectorXd gradient = a + 0.4 * H.transpose() * (r - y(a));
    EXPECT_LT((next - gradient).cwiseAbs().maxCoeff(), 1e-9) << alpha;
  }
}

TEST(ModelFreeIlc, HandCaseOfThreeSamples) {
  const ModelFreeIlc ilc(2.0, 0.5, 3);
  Eigen::Vector3d a(1, 2, 3), e(1, 0, -1), p(0, 0, 0), q(0, 0, 0), next(0, 0, 0);
  ASSERT_EQ(ilc.mean_probe(a, p), UpdateStatus::kOk);
  EXPECT_EQ(p, Eigen::Vector3d(2, 2, 2));
  ASSERT_EQ(ilc.perturbed_probe(a, e, q), UpdateStatus::kOk);
  EXPECT_EQ(q, Eigen::Vector3d(0, 2, 4));  // 2 + 2 * (-1, 0, 1)
  // y_pert - y_mean = (-1, 2, 4), reversed (4, 2, -1), times beta / alpha = 0.25.
  ASSERT_EQ(ilc.update(a, Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 3, 5), next), UpdateStatus::kOk);
  EXPECT_EQ(next, Eigen::Vector3d(2, 2.5, 2.75));
}

TEST(ModelFreeIlc, ConvergesMonotonicallyOnAnLtiPlant) {
  const int n = 200;
  const Eigen::MatrixXd H = lifted(n);
  const double sigma = H.operatorNorm();
  const ModelFreeIlc ilc(0.1, 1.0 / (sigma * sigma), n);
  Eigen::VectorXd r(n), a = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < n; ++k) r[k] = std::sin(0.03 * k);
  const auto y = [&](const Eigen::VectorXd& u) -> Eigen::VectorXd { return H * u; };
  double before = r.norm();
  for (int i = 0; i < 30; ++i) {
    a = iterate(ilc, y, r, a);
    const double now = (r - y(a)).norm();
    EXPECT_LE(now, before * (1 + 1e-12)) << i;
    before = now;
  }
  EXPECT_LT(before, 0.2 * r.norm());
}

TEST(ModelFreeIlc, DecreasesTheCostOnAMildlyNonlinearMap) {
  // y = z + 0.2 z^3 with z = H a: no model of it is given, the probes measure it.
  const int n = 100;
  const Eigen::MatrixXd H = lifted(n);
  const double sigma = H.operatorNorm();
  const ModelFreeIlc ilc(0.05, 0.5 / (sigma * sigma), n);
  Eigen::VectorXd r(n), a = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < n; ++k) r[k] = 0.8 * std::sin(0.06 * k);
  const auto y = [&](const Eigen::VectorXd& u) -> Eigen::VectorXd {
    const Eigen::ArrayXd z = (H * u).array();
    return (z + 0.2 * z.cube()).matrix();
  };
  const double first = (r - y(a)).squaredNorm();
  double before = first;
  for (int i = 0; i < 10; ++i) {
    a = iterate(ilc, y, r, a);
    const double now = (r - y(a)).squaredNorm();
    EXPECT_LT(now, before) << i;
    before = now;
  }
  EXPECT_LT(before, 0.5 * first);
}

TEST(ModelFreeIlc, RefusesWhatDoesNotFit) {
  EXPECT_THROW(ModelFreeIlc(0.0, 1.0, 3), std::invalid_argument);
  EXPECT_THROW(ModelFreeIlc(1.0, -1.0, 3), std::invalid_argument);
  EXPECT_THROW(ModelFreeIlc(std::numeric_limits<double>::infinity(), 1.0, 3), std::invalid_argument);
  EXPECT_THROW(ModelFreeIlc(1e-300, 1e300, 3), std::invalid_argument);  // beta / alpha overflows
  EXPECT_THROW(ModelFreeIlc(1.0, 1.0, 0), std::invalid_argument);
  const ModelFreeIlc ilc(1.0, 1.0, 3);
  Eigen::VectorXd a = Eigen::VectorXd::Ones(3), out(3), short_(2);
  EXPECT_EQ(ilc.mean_probe(short_, out), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(ilc.perturbed_probe(a, short_, out), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(ilc.update(a, a, short_, out), UpdateStatus::kSizeMismatch);
  Eigen::VectorXd bad = a;
  bad[1] = std::nan("");
  EXPECT_EQ(ilc.mean_probe(bad, out), UpdateStatus::kNonFinite);
  EXPECT_EQ(ilc.perturbed_probe(a, bad, out), UpdateStatus::kNonFinite);
  EXPECT_EQ(ilc.update(a, a, bad, out), UpdateStatus::kNonFinite);
}
