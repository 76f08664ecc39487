// Filtered ILC u_{i+1} = Q (u_i + L e_i): hand cases of L, the unfiltered law is P-type
// (3.8) bit for bit, and Q keeps what lies above its cutoff out of the learned signal.
#include "learning/filtered_ilc.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace iterum::learning;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(FilteredIlc, WithoutQAndDerivativeItIsPTypeIlcBitForBit) {
  const int n = 50;
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0), e(n);
  for (int k = 0; k < n; ++k) e[k] = std::sin(0.3 * k);
  FilteredIlc f({0.4, 0.0, 2}, {}, 1e-3);
  PTypeIlc p(0.4, 2);
  Eigen::VectorXd a(n), b(n);
  ASSERT_EQ(f.update(u, e, a), UpdateStatus::kOk);
  ASSERT_EQ(p.update(u, e, b), UpdateStatus::kOk);
  EXPECT_EQ(a, b);
}

TEST(FilteredIlc, PdTypeIsMatlabsLawWithItsLead) {
  // u_{i+1}(t) = u_i(t) + γp e(t+1) + γd (e(t+1) - e(t)), the last sample held at the end.
  Eigen::VectorXd u(4), e(4), next(4);
  u << 1, 2, 3, 4;
  e << 0.5, -1.0, 2.0, 4.0;
  FilteredIlc f({0.5, 0.25, 1}, {}, 1e-3);
  ASSERT_EQ(f.update(u, e, next), UpdateStatus::kOk);
  EXPECT_DOUBLE_EQ(next[0], 1 + 0.5 * -1.0 + 0.25 * (-1.0 - 0.5));
  EXPECT_DOUBLE_EQ(next[1], 2 + 0.5 * 2.0 + 0.25 * (2.0 + 1.0));
  EXPECT_DOUBLE_EQ(next[2], 3 + 0.5 * 4.0 + 0.25 * (4.0 - 2.0));
  EXPECT_DOUBLE_EQ(next[3], 4 + 0.5 * 4.0);  // e(4) past the end: e(3), and no difference
}

TEST(FilteredIlc, QFiltersWhatIsLearnedAboveItsCutoff) {
  const int n = 3000;
  const double h = 1e-3;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n), slow(n), fast(n), next(n);
  for (int k = 0; k < n; ++k) {
    slow[k] = std::sin(2 * kPi * 1.0 * k * h);
    fast[k] = std::sin(2 * kPi * 200.0 * k * h);
  }
  FilteredIlc f({1.0, 0.0, 0}, {4, 20.0}, h);
  ASSERT_EQ(f.update(u, fast, next), UpdateStatus::kOk);
  EXPECT_LT(next.segment(500, 2000).cwiseAbs().maxCoeff(), 1e-4);  // 200 Hz: not learned
  ASSERT_EQ(f.update(u, slow, next), UpdateStatus::kOk);
  EXPECT_LT((next - slow).segment(500, 2000).cwiseAbs().maxCoeff(), 1e-6);  // 1 Hz: learned whole
}

TEST(FilteredIlc, FrequencyResponsesForTheConvergenceCondition) {
  const double h = 1e-3, w = 2 * kPi * 50.0;
  FilteredIlc p({0.3, 0.0, 1}, {}, h);
  EXPECT_NEAR(std::abs(p.l_response(w) - 0.3 * std::polar(1.0, w * h)), 0.0, 1e-15);  // γ e^{jwh}
  EXPECT_EQ(p.q_gain(w), 1.0);
  FilteredIlc pd({0.3, 0.2, 2}, {2, 50.0}, h);
  const auto expected = std::polar(1.0, 2 * w * h) * (0.3 + 0.2 * (1.0 - std::polar(1.0, -w * h)));
  EXPECT_NEAR(std::abs(pd.l_response(w) - expected), 0.0, 1e-15);
  EXPECT_NEAR(pd.q_gain(w), 0.5, 1e-9);  // at the cutoff
}

TEST(FilteredIlc, RefusesBadSettingsAndBadSamples) {
  EXPECT_THROW(FilteredIlc({0.1, 0.1, 0}, {}, 1e-3), std::invalid_argument);  // derivative without lead
  EXPECT_THROW(FilteredIlc({0.1, 0.0, -1}, {}, 1e-3), std::invalid_argument);
  EXPECT_THROW(FilteredIlc({NAN, 0.0, 1}, {}, 1e-3), std::invalid_argument);
  EXPECT_THROW(FilteredIlc({0.1, 0.0, 1}, {2, 600.0}, 1e-3), std::invalid_argument);  // above Nyquist
  FilteredIlc f({0.1, 0.0, 1}, {}, 1e-3);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3), e = Eigen::VectorXd::Zero(3), next(3), shorter(2);
  EXPECT_EQ(f.update(u, e, shorter), UpdateStatus::kSizeMismatch);
  e[1] = INFINITY;
  EXPECT_EQ(f.update(u, e, next), UpdateStatus::kNonFinite);
}
