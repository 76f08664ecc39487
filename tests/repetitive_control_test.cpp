#include "learning/repetitive_control.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "learning/metrics.hpp"
#include "plant/lti_plant.hpp"

using iterum::learning::RepetitiveControl;
using iterum::learning::TrackingMetrics;
using iterum::learning::UpdateStatus;
using iterum::learning::theorem_5_1_factor;
using iterum::learning::tracking_metrics;
using iterum::plant::LtiPlant;
using iterum::plant::LtiPlantOptions;
using iterum::plant::TransferFunction;

namespace {
constexpr double kPi = 3.14159265358979323846;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

TEST(RepetitiveControl, LawFiveThreeByHandWithTheTimeShift) {
  // T = 4, N̄ = 2 (assumed delay N = 2): u_{i+1}(k) = u_{i-1}(k) + γ e_i(k - 1).
  const RepetitiveControl rc = RepetitiveControl::delay_compensating(0.5, 4, 2);
  EXPECT_EQ(rc.time_shift_samples(), 2);
  EXPECT_EQ(rc.assumed_delay_samples(), 2);
  Eigen::Vector4d u_two_back(1, 2, 3, 4), e_two_back(10, 20, 30, 40), e_last(100, 200, 300, 400), next;
  // Entries are e(1) .. e(T). e_i(-1) = e_{i-1}(3), e_i(0) = e_{i-1}(4), then e_i(1), e_i(2).
  ASSERT_EQ(rc.update(u_two_back, e_two_back, e_last, next), UpdateStatus::kOk);
  EXPECT_DOUBLE_EQ(next[0], 1 + 0.5 * 30);
  EXPECT_DOUBLE_EQ(next[1], 2 + 0.5 * 40);
  EXPECT_DOUBLE_EQ(next[2], 3 + 0.5 * 100);
  EXPECT_DOUBLE_EQ(next[3], 4 + 0.5 * 200);
}

TEST(RepetitiveControl, UsualRcAndTheDelayFreeShift) {
  Eigen::Vector3d u(1, 1, 1), e_two_back(kNaN, kNaN, kNaN), e_last(2, 4, 6), next;
  // N̄ = 0: u_{i+1}(k) = u_{i-1}(k) + γ e_i(k + 1); cycle i-1's error is never read.
  const RepetitiveControl usual = RepetitiveControl::usual(0.25, 3);
  ASSERT_EQ(usual.update(u, e_two_back, e_last, next), UpdateStatus::kOk);
  EXPECT_DOUBLE_EQ(next[0], 1.5);
  EXPECT_DOUBLE_EQ(next[2], 2.5);
  // N = 0 (N̄ = T): u_{i+1}(k) = u_{i-1}(k) + γ e_{i-1}(k + 1), cycle i's error unread.
  const RepetitiveControl no_delay = RepetitiveControl::delay_compensating(0.25, 3, 0);
  e_two_back << 8, 12, 16;
  ASSERT_EQ(no_delay.update(u, e_two_back, Eigen::Vector3d::Constant(kNaN), next), UpdateStatus::kNonFinite);
  ASSERT_EQ(no_delay.update(u, e_two_back, e_last, next), UpdateStatus::kOk);
  EXPECT_DOUBLE_EQ(next[0], 3.0);
  EXPECT_DOUBLE_EQ(next[2], 5.0);
  // In place over the input two cycles back (a two-slot memory).
  ASSERT_EQ(usual.update(u, e_two_back, e_last, u), UpdateStatus::kOk);
  EXPECT_DOUBLE_EQ(u[1], 2.0);
}

TEST(RepetitiveControl, StatusesAndRejections) {
  const RepetitiveControl rc(0.1, 4, 1);
  Eigen::Vector4d a = Eigen::Vector4d::Zero(), next;
  Eigen::Vector3d short_one = Eigen::Vector3d::Zero();
  EXPECT_EQ(rc.update(a, a, short_one, next), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(rc.update(a, a, a, short_one), UpdateStatus::kSizeMismatch);
  Eigen::Vector4d bad = a;
  bad[3] = kNaN;
  EXPECT_EQ(rc.update(bad, a, a, next), UpdateStatus::kNonFinite);
  EXPECT_EQ(rc.update(a, bad, a, next), UpdateStatus::kNonFinite);  // N̄ = 1 reads e_{i-1}
  EXPECT_THROW(RepetitiveControl(kNaN, 4, 1), std::invalid_argument);
  EXPECT_THROW(RepetitiveControl(0.1, 0, 0), std::invalid_argument);
  EXPECT_THROW(RepetitiveControl(0.1, 4, 5), std::invalid_argument);
  EXPECT_THROW(RepetitiveControl(0.1, 4, -1), std::invalid_argument);
  EXPECT_THROW(RepetitiveControl::delay_compensating(0.1, 4, 5), std::invalid_argument);  // delay > period
  EXPECT_THROW(RepetitiveControl::delay_compensating(0.1, 4, -1), std::invalid_argument);
}

TEST(RepetitiveControl, PerPeriodUpdateIsTheLawOnTheUnbrokenTimeAxis) {
  // With no reset, (5.3) and N̄ = T - N read, on the global sample axis n = iT + k,
  //     u(n) = u(n - 2T) + γ e(n - 2T + N + 1),   e(m) = x_d - x at sample m.
  // Check the per-period index bookkeeping against that one-line recursion.
  const int T = 7, N = 3, cycles = 6;
  const double gamma = 0.3;
  const RepetitiveControl rc = RepetitiveControl::delay_compensating(gamma, T, N);
  std::vector<double> e_global(static_cast<std::size_t>(T * cycles + 1), 0.0);  // e(0) unused
  for (std::size_t m = 1; m < e_global.size(); ++m) e_global[m] = std::sin(0.7 * static_cast<double>(m)) + 0.01 * static_cast<double>(m);
  Eigen::VectorXd u_init(T);
  for (int k = 0; k < T; ++k) u_init[k] = 0.1 * k;
  std::vector<double> u_global;  // the recursion, with u(n < 0) = u_init and e(m < 1) = 0
  for (int n = 0; n < T * cycles; ++n) {
    const double back = n - 2 * T >= 0 ? u_global[static_cast<std::size_t>(n - 2 * T)] : u_init[n % T];
    const int m = n - 2 * T + N + 1;
    u_global.push_back(back + gamma * (m >= 1 ? e_global[static_cast<std::size_t>(m)] : 0.0));
  }
  Eigen::VectorXd u_two_back = u_init, u_last = u_init, e_two_back = Eigen::VectorXd::Zero(T), e_last(T), next(T);
  for (int i = 0; i < cycles; ++i) {
    for (int k = 0; k < T; ++k) {
      EXPECT_NEAR(u_last[k], u_global[static_cast<std::size_t>(i * T + k)], 1e-15) << i << " " << k;
      e_last[k] = e_global[static_cast<std::size_t>(i * T + k + 1)];  // e_i(k + 1)
    }
    ASSERT_EQ(rc.update(u_two_back, e_two_back, e_last, next), UpdateStatus::kOk);
    u_two_back = u_last;
    u_last = next;
    e_two_back = e_last;
  }
}

TEST(RepetitiveControl, TheoremFiveOneFactorByHand) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(10);
  g[4] = 0.5;  // a plant whose first Markov parameter is at lag 4 (N = 3)
  g[6] = 0.25;
  // T = 8: N̄ = T - N = 5 reads lag T - N̄ + 1 = 4: |1 - 0.4 * 0.5| = 0.8, roots of (5.14) √0.8.
  EXPECT_DOUBLE_EQ(theorem_5_1_factor(0.4, g, 8, 5), 0.8);
  EXPECT_DOUBLE_EQ(theorem_5_1_factor(0.4, g, 8, 3), 0.9);   // delay over-estimated by 2: C F² G
  EXPECT_DOUBLE_EQ(theorem_5_1_factor(0.4, g, 8, 6), 1.0);   // under-estimated: reads lag 3, g = 0
  EXPECT_THROW(theorem_5_1_factor(0.4, g, 8, 9), std::invalid_argument);
  EXPECT_THROW(theorem_5_1_factor(0.4, g, 9, 0), std::invalid_argument);  // needs g[10]
}

// ---- Section 5.4: G(s) = 25/(s+5)² e^{-2s} (5.40), x_d(t) = sin(2πt / 4 s) -------------
//
// Choices where the thesis is silent, implied by its first-cycle figures: h = 10 ms
// (T = 400, N = 200); reference amplitude 1; RC acts on the open-loop plant (no feedback
// controller) and its first-cycle input is the reference itself, u_0 = x_d (equivalently
// u = x_d + u_RC with the RC memory starting at zero). That gives cycle 1 e_MAX = 1.826,
// e_RMS = 1.052 for 1.83 / 1.05; a zero first input gives 1 / 0.707. Measurement noise of
// section 5.4.3: Gaussian, σ = 0.01 (1 % of the amplitude), because cycle 30's e_MAX grows
// with σ (0.140 at σ = 0, 0.148 at 0.005, 0.158 at 0.01, 0.179 at 0.02; means over 20 seeds)
// and 0.01 is the round level nearest the thesis' 0.155; e_RMS barely moves (0.055 .. 0.058).
// Per-cycle errors are over e_i(1) .. e_i(T), the lifted error vector of (5.6).
namespace {
struct Section54 {
  double gain = 0.4;
  bool usual = false;
  double plant_delay_s = 2.0;
  double assumed_delay_s = 2.0;
  double noise_std = 0.0;
  std::uint64_t seed = 1;
  bool first_input_is_reference = true;
  int cycles = 30;
};

std::vector<TrackingMetrics> run_section_5_4(const Section54& c) {
  const double h = 0.01;
  const int T = 400;
  LtiPlantOptions o;
  o.input_delay_s = c.plant_delay_s;
  o.measurement_noise_std = c.noise_std;
  o.noise_seed = c.seed;
  LtiPlant plant(TransferFunction{{25.0}, {1.0, 10.0, 25.0}}, h, o);
  const RepetitiveControl rc = c.usual ? RepetitiveControl::usual(c.gain, T)
                                       : RepetitiveControl::delay_compensating(
                                             c.gain, T, static_cast<int>(std::lround(c.assumed_delay_s / h)));
  auto x_d = [](double t) { return std::sin(2 * kPi * t / 4.0); };
  Eigen::VectorXd u_two_back(T), u_last(T), next(T), e_two_back = Eigen::VectorXd::Zero(T), e_last(T);
  for (int k = 0; k < T; ++k) u_last[k] = c.first_input_is_reference ? x_d(k * h) : 0.0;
  u_two_back = u_last;  // u_{-1} = u_0, e_{-1} = 0
  std::vector<TrackingMetrics> per_cycle;
  long n = 0;  // global sample, never reset: the plant state carries over
  for (int i = 0; i < c.cycles; ++i) {
    for (int k = 0; k < T; ++k) {
      plant.step(u_last[k]);
      ++n;
      e_last[k] = x_d(static_cast<double>(n) * h) - plant.output();  // e_i(k + 1), measured
    }
    per_cycle.push_back(tracking_metrics(e_last));
    EXPECT_EQ(rc.update(u_two_back, e_two_back, e_last, next), UpdateStatus::kOk);
    u_two_back = u_last;
    u_last = next;
    e_two_back = e_last;
  }
  return per_cycle;
}

double relative(double ours, double thesis) { return std::abs(ours - thesis) / thesis; }
}  // namespace

TEST(RepetitiveControlSection5_4, FirstCycleFiguresImplyTheReferenceAsFirstInput) {
  const std::vector<TrackingMetrics> ref = run_section_5_4({});
  EXPECT_NEAR(ref[0].e_max, 1.83, 0.005);  // ours 1.8264
  EXPECT_NEAR(ref[0].e_rms, 1.05, 0.005);  // ours 1.0520
  Section54 zero;
  zero.first_input_is_reference = false;
  zero.cycles = 1;
  const std::vector<TrackingMetrics> z = run_section_5_4(zero);
  EXPECT_NEAR(z[0].e_max, 1.0, 1e-6);  // the plant output is 0 for the whole first 2 s...
  EXPECT_NEAR(z[0].e_rms, std::sqrt(0.5), 1e-3);  // ...and x_d - 0 over 4 s: not 1.83 / 1.05
}

TEST(RepetitiveControlSection5_4, UsualRcDivergesWithASmallGain) {
  Section54 c;
  c.usual = true;
  c.gain = 0.05;
  const std::vector<TrackingMetrics> m = run_section_5_4(c);
  EXPECT_NEAR(m[0].e_max, 1.83, 0.005);
  for (std::size_t i = 2; i < m.size(); ++i) EXPECT_GT(m[i].e_rms, m[i - 1].e_rms) << "cycle " << i + 1;
  EXPECT_GT(m[29].e_max, 1.5 * m[0].e_max);  // ours 1.83 -> 3.15 after 30 cycles
}

TEST(RepetitiveControlSection5_4, NewRcWithTheExactDelayConverges) {
  const std::vector<TrackingMetrics> m = run_section_5_4({});
  // Odd and even cycles are two interleaved sequences (5.13): each falls every two cycles.
  for (std::size_t i = 3; i < m.size(); ++i) EXPECT_LT(m[i].e_rms, m[i - 2].e_rms) << "cycle " << i + 1;
  EXPECT_LT(relative(m[29].e_max, 0.021), 0.10);  // ours 0.0220 (+4.6 %)
  EXPECT_LT(relative(m[29].e_rms, 0.014), 0.10);  // ours 0.0152 (+8.2 %)
}

TEST(RepetitiveControlSection5_4, NewRcSurvivesA40PercentDelayErrorAndNoise) {
  // The RC assumes 2.8 s while the plant's delay is 2 s (see below for the other reading).
  Section54 c;
  c.assumed_delay_s = 2.8;
  c.noise_std = 0.01;
  c.seed = 1;
  const std::vector<TrackingMetrics> m = run_section_5_4(c);
  EXPECT_NEAR(m[0].e_max, 1.83, 0.005 + 3 * c.noise_std);  // ours 1.848: 1.826 plus noise on the crest
  EXPECT_NEAR(m[0].e_rms, 1.05, 0.005);                     // ours 1.052
  // Seed 1: 0.1507 (-2.8 %); over seeds 1..20 cycle 30's e_MAX spans 0.150 .. 0.172.
  EXPECT_LT(relative(m[29].e_max, 0.155), 0.10);
  EXPECT_LT(relative(m[29].e_rms, 0.054), 0.05);  // ours 0.0555 (+2.7 %)
}

TEST(RepetitiveControlSection5_4, UnderEstimatedDelayDivergesAndChangesTheFirstCycle) {
  // The other reading of "the time-delay is chosen as 2.8 s": the plant has 2.8 s and the RC
  // assumes 2 s. Cycle 1 is then 1.18 / 0.82 (not 1.83 / 1.05) and the error grows: the law
  // reads an error sample the input has not reached yet (Theorem 5.1's CG becomes 0).
  Section54 c;
  c.plant_delay_s = 2.8;
  c.assumed_delay_s = 2.0;
  const std::vector<TrackingMetrics> m = run_section_5_4(c);
  EXPECT_LT(m[0].e_max, 1.3);
  EXPECT_GT(m[29].e_rms, 4 * m[0].e_rms);
}

TEST(RepetitiveControlSection5_4, TheoremFiveOneFigures) {
  LtiPlantOptions o;
  o.input_delay_s = 2.0;
  const LtiPlant plant(TransferFunction{{25.0}, {1.0, 10.0, 25.0}}, 0.01, o);
  Eigen::VectorXd g(500);
  plant.markov_parameters(g);
  // CG = step response after one sample = 1 - e^{-5h}(1 + 5h).
  const double cg = 1 - std::exp(-0.05) * 1.05;
  EXPECT_NEAR(g[201], cg, 1e-15);
  EXPECT_NEAR(theorem_5_1_factor(0.4, g, 400, 200), 1 - 0.4 * cg, 1e-15);  // 0.999516: exact delay
  // Over-estimated by 80 samples: reads C F^80 G, the impulse response 0.8 s after the delay.
  EXPECT_NEAR(theorem_5_1_factor(0.4, g, 400, 120), 1 - 0.4 * g[281], 1e-15);
  EXPECT_NEAR(theorem_5_1_factor(0.4, g, 400, 120), 0.998562, 1e-6);
  // Usual RC (N̄ = 0, ΔL = T_r - L of (5.15)): reads C F^{T-N} G, 2 s after the delay.
  EXPECT_NEAR(theorem_5_1_factor(0.05, g, 400, 0), 0.9999989, 1e-7);
}

TEST(RepetitiveControlSection5_4, WithoutAFilterTheLawDivergesSlowlyAtHighFrequency) {
  // Not a thesis claim but a property of (5.3) as written on this plant: per two cycles a
  // component at ω is multiplied by |1 - γ e^{jω(N+1)h} P(e^{jωh})|, which is 0.73 at the
  // reference's 1.57 rad/s but 1.05 near 8 rad/s, where 25/(s+5)² lags by more than 90°.
  // The error bottoms out around cycle 40 and then grows, although |1 - γCG| < 1.
  Section54 c;
  c.cycles = 200;
  const std::vector<TrackingMetrics> m = run_section_5_4(c);
  EXPECT_LT(m[39].e_max, 0.01);   // ours 0.0048
  EXPECT_GT(m[199].e_max, 10 * m[39].e_max);  // ours 0.26
}
