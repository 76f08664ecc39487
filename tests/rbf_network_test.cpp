// RbfNetwork (thesis (3.1)-(3.6)) against hand-computed cases. The section 3.4 schemes
// that use it run through the role objects in thesis_ch3_test.cpp.
#include "learning/rbf_network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>


using namespace iterum;
using learning::RbfNetwork;
using learning::RbfParameters;
using learning::UpdateStatus;

namespace {

constexpr double kH = 0.0004;      // 2.5 kHz
constexpr Eigen::Index kN = 15001; // samples of the 6 s trial, both ends

RbfParameters thesis_rbf() { return RbfParameters{}; }  // L = 101, sigma = 0.042, gamma = 0.015

// ---------------------------------------------------------------------------------
// Hand-computed cases

TEST(RbfNetwork, StructureOfSection3_4) {
  const RbfNetwork net(thesis_rbf(), kH, kN);
  EXPECT_EQ(net.centres(), 101);
  EXPECT_DOUBLE_EQ(net.spacing_s(), 0.06);  // [0, 6] in 100 equal intervals
  EXPECT_DOUBLE_EQ(net.centre_s(0), 0.0);
  EXPECT_DOUBLE_EQ(net.centre_s(100), 6.0);
  // sigma = d / sqrt(2): 0.0424 for L = 101 (the thesis' 0.042), 0.0849 for L = 51
  EXPECT_NEAR(RbfNetwork::rule_of_thumb_spread_s(101, 6.0), 0.042426, 1e-6);
  EXPECT_NEAR(RbfNetwork::rule_of_thumb_spread_s(51, 6.0), 0.084853, 1e-6);
  EXPECT_EQ(net.centres_per_sample(), 9);  // +-6 sigma = +-0.252 s: centres j-4..j+4
  EXPECT_TRUE(net.weights().isZero(0.0));   // zero initial weights (section 3.5.1)
}

TEST(RbfNetwork, BasisAtACentreAndOneSpacingAway) {
  const RbfNetwork net(thesis_rbf(), kH, kN);
  EXPECT_DOUBLE_EQ(net.basis(50, 3.0), 1.0);
  // exp(-0.06^2 / (2 * 0.042^2)) = exp(-1.0204082) = 0.3604478
  EXPECT_NEAR(net.basis(50, 3.06), 0.3604477885978211, 1e-15);
  EXPECT_NEAR(net.basis(51, 3.0), 0.3604477885978211, 1e-15);
  // with sigma = d / sqrt(2) one spacing away is exactly exp(-1)
  RbfParameters p = thesis_rbf();
  p.spread_s = RbfNetwork::rule_of_thumb_spread_s(101, 6.0);
  EXPECT_NEAR(RbfNetwork(p, kH, kN).basis(10, 0.66), std::exp(-1.0), 1e-15);
}

TEST(RbfNetwork, OneUpdateStepByHand) {
  RbfNetwork net(thesis_rbf(), kH, kN);
  // (3.6) at t_r = c_50 = 3 s with e = 2: omega_j = gamma e phi_j(3 s)
  ASSERT_EQ(net.adapt(3.0, 2.0), UpdateStatus::kOk);
  const double phi1 = 0.3604477885978211, phi2 = 0.016879884148789926;
  // (to rounding: c_51 = 51 * 0.06 s is not exactly 3.06 s in binary)
  EXPECT_NEAR(net.weights()[50], 0.03, 1e-16);
  EXPECT_NEAR(net.weights()[51], 0.03 * phi1, 1e-16);
  EXPECT_NEAR(net.weights()[49], 0.03 * phi1, 1e-16);
  EXPECT_NEAR(net.weights()[48], 0.03 * phi2, 1e-16);
  EXPECT_EQ(net.weights()[55], 0.0);  // 0.3 s > 6 sigma away: truncated
  // (3.3) at 3 s: 0.03 (1 + 2 (phi1^2 + phi2^2 + phi3^2 + phi4^2))
  EXPECT_NEAR(net.output_m(3.0), 0.03781245296050557, 1e-16);
  // the sampled version: sample 7500 is t = 3 s
  RbfNetwork sampled(thesis_rbf(), kH, kN);
  ASSERT_EQ(sampled.adapt_at_sample(7500, 2.0), UpdateStatus::kOk);
  EXPECT_NEAR(sampled.output_at_sample_m(7500), 0.03781245296050557, 1e-16);
}

TEST(RbfNetwork, BatchEqualsSequentialPerSampleUpdatesForAFixedError) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-5);
  Eigen::VectorXd e(kN);
  for (Eigen::Index k = 0; k < kN; ++k) e[k] = 1e-5 * std::sin(2.0 * k * kH) + noise(rng);

  RbfNetwork batch(thesis_rbf(), kH, kN), per_sample(thesis_rbf(), kH, kN), by_time(thesis_rbf(), kH, kN);
  ASSERT_EQ(batch.adapt_trial(e), UpdateStatus::kOk);
  for (Eigen::Index k = 0; k < kN; ++k) {
    ASSERT_EQ(per_sample.adapt_at_sample(k, e[k]), UpdateStatus::kOk);
    ASSERT_EQ(by_time.adapt(static_cast<double>(k) * kH, e[k]), UpdateStatus::kOk);
  }
  for (int j = 0; j < batch.centres(); ++j) {
    EXPECT_DOUBLE_EQ(batch.weights()[j], per_sample.weights()[j]) << j;
    EXPECT_DOUBLE_EQ(batch.weights()[j], by_time.weights()[j]) << j;
  }
  Eigen::VectorXd out(kN);
  ASSERT_EQ(batch.output_trial_m(out), UpdateStatus::kOk);
  for (Eigen::Index k = 0; k < kN; k += 997) {
    EXPECT_EQ(out[k], batch.output_m(static_cast<double>(k) * kH)) << k;  // table == direct, bit for bit
  }
}

TEST(RbfNetwork, TruncationAtSixSpreadsIsNegligible) {
  RbfParameters full = thesis_rbf();
  full.truncation_spreads = std::numeric_limits<double>::infinity();
  RbfNetwork a(thesis_rbf(), kH, kN), b(full, kH, kN);
  EXPECT_EQ(b.centres_per_sample(), 101);
  Eigen::VectorXd e(kN), xa(kN), xb(kN);
  for (Eigen::Index k = 0; k < kN; ++k) e[k] = 1e-5 * std::cos(3.0 * k * kH);
  ASSERT_EQ(a.adapt_trial(e), UpdateStatus::kOk);
  ASSERT_EQ(b.adapt_trial(e), UpdateStatus::kOk);
  ASSERT_EQ(a.output_trial_m(xa), UpdateStatus::kOk);
  ASSERT_EQ(b.output_trial_m(xb), UpdateStatus::kOk);
  EXPECT_LT((xa - xb).cwiseAbs().maxCoeff(), 1e-7 * xb.cwiseAbs().maxCoeff());
}

// (3.6) summed over a trial of constant error e moves x_RBF by
// gamma (sigma sqrt(2 pi) / h) (sigma sqrt(2 pi) / d) e = gamma 2 pi sigma^2 / (h d) e:
// the sampling time is part of the learning rate.
TEST(RbfNetwork, PerTrialGainScalesWithOneOverTheSampleTime) {
  for (const double h : {0.0004, 0.001}) {
    const Eigen::Index n = static_cast<Eigen::Index>(std::lround(6.0 / h)) + 1;
    RbfNetwork net(thesis_rbf(), h, n);
    ASSERT_EQ(net.adapt_trial(Eigen::VectorXd::Ones(n)), UpdateStatus::kOk);
    const double expected = 0.015 * 2.0 * M_PI * 0.042 * 0.042 / (h * 0.06);  // 6.93 at 2.5 kHz, 2.77 at 1 kHz
    EXPECT_NEAR(net.output_m(3.0), expected, 1e-3 * expected) << "h = " << h;
  }
}

TEST(RbfNetwork, UnitsOnlyScaleTheWeights) {
  // gamma is dimensionless: the network fed µm answers in µm, 1e6 times the metre answer
  RbfNetwork in_m(thesis_rbf(), kH, kN), in_um(thesis_rbf(), kH, kN);
  for (Eigen::Index k = 0; k < kN; ++k) {
    const double e_m = 1e-5 * std::sin(5.0 * k * kH);
    ASSERT_EQ(in_m.adapt_at_sample(k, e_m), UpdateStatus::kOk);
    ASSERT_EQ(in_um.adapt_at_sample(k, e_m * 1e6), UpdateStatus::kOk);
  }
  for (Eigen::Index k = 0; k < kN; k += 1001) {
    EXPECT_NEAR(in_um.output_at_sample_m(k), 1e6 * in_m.output_at_sample_m(k),
                1e-12 * std::abs(in_um.output_at_sample_m(k)) + 1e-18);
  }
}

TEST(RbfNetwork, RejectsMalformedStructureLoudly) {
  auto with = [](auto edit) {
    RbfParameters p;
    edit(p);
    return p;
  };
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.centres = 1; }), kH, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.spread_s = 0.0; }), kH, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.period_s = -6.0; }), kH, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.gain = -0.1; }), kH, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.gain = std::nan(""); }), kH, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.truncation_spreads = 0.0; }), kH, kN),
               std::invalid_argument);
  EXPECT_THROW(RbfNetwork(thesis_rbf(), 0.0, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(thesis_rbf(), kH, 0), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(thesis_rbf(), kH, kN + 2), std::invalid_argument);  // runs 0.8 ms past T_p
  EXPECT_NO_THROW(RbfNetwork(thesis_rbf(), 0.0023, 2610));  // N = round(6 / 2.3 ms): last sample 0.7 ms past
}

TEST(RbfNetwork, StatusReturnsLeaveTheWeightsUntouched) {
  RbfNetwork net(thesis_rbf(), kH, kN);
  ASSERT_EQ(net.adapt_at_sample(100, 1e-6), UpdateStatus::kOk);
  const Eigen::VectorXd before = net.weights();
  Eigen::VectorXd e = Eigen::VectorXd::Constant(kN, 1e-6);
  e[kN / 2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(net.adapt_trial(e), UpdateStatus::kNonFinite);
  EXPECT_EQ(net.adapt_trial(Eigen::VectorXd::Zero(kN - 1)), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(net.adapt_at_sample(kN, 1e-6), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(net.adapt_at_sample(-1, 1e-6), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(net.adapt_at_sample(5, std::numeric_limits<double>::infinity()), UpdateStatus::kNonFinite);
  EXPECT_EQ(net.adapt(1.0, std::nan("")), UpdateStatus::kNonFinite);
  EXPECT_EQ(net.set_weights(Eigen::VectorXd::Zero(100)), UpdateStatus::kSizeMismatch);
  EXPECT_TRUE(net.weights() == before);
  EXPECT_TRUE(std::isnan(net.output_at_sample_m(kN)));
  Eigen::VectorXd shorter(kN - 1);
  EXPECT_EQ(net.output_trial_m(shorter), UpdateStatus::kSizeMismatch);
  net.reset_weights();
  EXPECT_TRUE(net.weights().isZero(0.0));
}

}  // namespace
