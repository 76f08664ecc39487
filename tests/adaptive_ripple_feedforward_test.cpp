#include "learning/adaptive_ripple_feedforward.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "learning/metrics.hpp"
#include "learning/pid_controller.hpp"
#include "learning/trajectory.hpp"
#include "plant/pmlm_plant.hpp"

using namespace iterum::learning;
using iterum::plant::PmlmParameters;
using iterum::plant::PmlmPlant;

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
// Section 2.5: a = K_f K_e/(R M), b = K_f/(R M), A1 = 8 N / M, A2 = 0.
constexpr double kA = 130.0 * 123.0 / (16.8 * 5.4);  // 176.2566 1/s
constexpr double kB = 130.0 / (16.8 * 5.4);          // 1.4330 m/(V s²)
constexpr double kA1 = 8.0 / 5.4;                    // 1.4815 m/s²
constexpr double kRippleFrequency_per_mm = 0.0143;

AdaptiveRippleFeedforwardConfig section_2_5_config(double sample_time_s) {
  AdaptiveRippleFeedforwardConfig c;  // filter, θ̂(0) = [0 1 0 0], P(0) = 1e5 I by default
  c.sample_time_s = sample_time_s;
  c.ripple_spatial_frequency_per_m = spatial_frequency_per_m_from_per_mm(kRippleFrequency_per_mm);
  return c;
}

// The ripple of section 2.5 (one harmonic) or (2.30) (two), x in m.
PmlmParameters section_2_5_plant(bool second_harmonic, bool electrical_dynamics) {
  PmlmParameters p;  // Table 2.1, no friction
  p.electrical_dynamics = electrical_dynamics;
  p.ripple_harmonics = second_harmonic ? 2 : 1;
  p.ripple[0] = {8.0, 1.0 / spatial_frequency_per_m_from_per_mm(0.0143), 0.0};
  p.ripple[1] = {0.4, 1.0 / spatial_frequency_per_m_from_per_mm(0.0286), 0.0};
  return p;
}

struct Scenario {
  double sample_time_s = 4e-4;  // 2.5 kHz, as the section 2.6 experiment
  bool adaptive = true;         // false: the section 2.6 PID alone (Figure 2.9)
  bool electrical_dynamics = false;
  bool second_harmonic = false;
  double encoder_resolution_m = 0.0;  // measured x rounded to this grid
  double noise_sigma_m = 0.0;         // plus white Gaussian noise, seeded
  std::uint32_t seed = 1;
  double model_frequency_per_mm = kRippleFrequency_per_mm;
  double initial_covariance = 1e5;  // P(0) = this · I
  int moves = 1;  // 1: 0 → 0.3 m in 3 s (2.29); 2: and back; ...
};

struct Outcome {
  TrackingMetrics error_um;            // whole run, e = x_d - x (true position)
  TrackingMetrics last_move_error_um;  // the last 3 s move
  Eigen::Vector4d estimate = Eigen::Vector4d::Zero();
  int statuses_not_ok = 0;
  int rls_rejections = 0;
  int gain_rejections = 0;
};

// Closed loop of Figure 2.6: per sample measure x_k, the device returns u_ff(t_k) from x_k
// and u_{k-1}, the PID adds u_fb, and u_k is held over the next sample (ZOH plant).
Outcome simulate(const Scenario& s) {
  PmlmPlant plant(section_2_5_plant(s.second_harmonic, s.electrical_dynamics), s.sample_time_s, 8);
  const MinimumJerkTrajectory trajectory(0.0, 0.3, 3.0, s.moves > 1);
  PidController pid(PidGains::section_2_6(), s.sample_time_s);
  AdaptiveRippleFeedforwardConfig cfg = section_2_5_config(s.sample_time_s);
  cfg.ripple_spatial_frequency_per_m = spatial_frequency_per_m_from_per_mm(s.model_frequency_per_mm);
  cfg.initial_covariance = s.initial_covariance * Eigen::Matrix4d::Identity();
  AdaptiveRippleFeedforward device(cfg);
  std::mt19937 rng(s.seed);
  const auto gaussian = [&rng] {  // Box-Muller on raw mt19937 output: the same on every library
    const double u1 = (static_cast<double>(rng()) + 0.5) / 4294967296.0;
    const double u2 = (static_cast<double>(rng()) + 0.5) / 4294967296.0;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  };
  const long per_move = std::lround(3.0 / s.sample_time_s);
  const long n = per_move * s.moves + 1;
  std::vector<double> error_um(static_cast<std::size_t>(n));
  Outcome out;
  double u = 0.0;
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * s.sample_time_s;
    // Repeated moves: the reference is periodic; the final sample of an odd number of
    // moves sits at the far end, 0.3 m.
    const bool at_far_end = k == n - 1 && s.moves % 2 == 1;
    const TrajectoryPoint ref =
        s.moves == 1 || at_far_end ? trajectory.at(std::min(t, 3.0)) : trajectory.at(std::fmod(t, trajectory.period_s()));
    double x = plant.position_m();
    if (s.noise_sigma_m > 0.0) x += s.noise_sigma_m * gaussian();
    if (s.encoder_resolution_m > 0.0) x = s.encoder_resolution_m * std::round(x / s.encoder_resolution_m);
    double feedforward_V = 0.0;
    if (s.adaptive) {
      const AdaptiveFeedforwardOutput ff = device.update(x, u, ref);
      out.statuses_not_ok += ff.status != FeedforwardStatus::kOk;
      out.rls_rejections += ff.status == FeedforwardStatus::kRlsRejected;
      out.gain_rejections += ff.status == FeedforwardStatus::kGainEstimateRejected;
      feedforward_V = ff.total_V();
    }
    u = feedforward_V + pid.update(ref.position_m, x).voltage_V;  // (2.18)
    error_um[static_cast<std::size_t>(k)] = (ref.position_m - plant.position_m()) * 1e6;
    plant.step(u);
  }
  const Eigen::Map<const Eigen::VectorXd> e(error_um.data(), n);
  out.error_um = tracking_metrics(e);
  out.last_move_error_um = tracking_metrics(e.tail(per_move + 1));
  out.estimate = device.estimate();
  return out;
}

double relative_error(double estimate, double truth) { return std::abs(estimate - truth) / std::abs(truth); }
}  // namespace

TEST(AdaptiveRippleFeedforward, SpatialFrequencyIsPerMetre) {
  // 0.0143 /mm (section 2.3, x in mm) is 14.3 /m: a 69.9 mm ripple period.
  EXPECT_DOUBLE_EQ(spatial_frequency_per_m_from_per_mm(0.0143), 14.3);
  const PmlmPlant p(section_2_5_plant(false, false), 1e-3, 1);
  EXPECT_NEAR(p.ripple_force_N(0.25 / 14.3), 8.0, 1e-12);  // the crest a quarter period in
}

TEST(AdaptiveRippleFeedforward, FeedforwardIsEquationTwoEighteen) {
  // With P(0) ≈ 0 the estimate stays at θ̂(0) and the output is (2.18) evaluated by hand.
  AdaptiveRippleFeedforwardConfig c = section_2_5_config(4e-4);
  c.initial_estimate << 176.2566, 1.433, 1.481, 0.2;
  c.initial_covariance = 1e-14 * Eigen::Matrix4d::Identity();
  AdaptiveRippleFeedforward device(c);
  const double x = 0.01;
  const AdaptiveFeedforwardOutput out = device.update(x, 0.0, {x, 0.1, 2.0});
  EXPECT_EQ(out.status, FeedforwardStatus::kOk);
  const double angle = kTwoPi * 14.3 * x;  // 0.8985 rad
  EXPECT_NEAR(out.inverse_V, (2.0 + 176.2566 * 0.1) / 1.433, 1e-9);
  EXPECT_NEAR(out.ripple_V, (1.481 * std::sin(angle) + 0.2 * std::cos(angle)) / 1.433, 1e-9);
  EXPECT_NEAR(out.total_V(), out.inverse_V + out.ripple_V, 1e-15);
  // The first sample starts the filters in their steady state: φ_f = [0, u, -sin, -cos].
  EXPECT_NEAR(device.regressor()(0), 0.0, 1e-15);
  EXPECT_NEAR(device.regressor()(2), -std::sin(angle), 1e-15);
  EXPECT_NEAR(device.regressor()(3), -std::cos(angle), 1e-15);
}

TEST(AdaptiveRippleFeedforward, IdentifiesTheReducedModelInOpenLoop) {
  // (2.10) with the 8 N ripple, driven by a rich voltage: the filtered regression (2.28)
  // holds up to the first-order-hold error, so RLS lands on a, b, A1, A2 = 0.
  const double h = 4e-4;
  PmlmPlant plant(section_2_5_plant(false, false), h, 8);
  AdaptiveRippleFeedforwardConfig c = section_2_5_config(h);
  c.initial_covariance = 1e9 * Eigen::Matrix4d::Identity();
  AdaptiveRippleFeedforward device(c);
  double u = 0.0;
  for (int k = 0; k <= 5000; ++k) {  // 2 s, about 0.2 m: three ripple periods
    const double t = k * h;
    ASSERT_NE(device.update(plant.position_m(), u, {}).status, FeedforwardStatus::kRlsRejected);
    u = 12.0 + 6.0 * std::sin(kTwoPi * 2.0 * t);
    plant.step(u);
  }
  const RippleModelEstimate m = device.model();
  EXPECT_LT(relative_error(m.a_per_s, kA), 1e-4) << m.a_per_s;
  EXPECT_LT(relative_error(m.b_m_per_V_s2, kB), 1e-4) << m.b_m_per_V_s2;
  EXPECT_LT(relative_error(m.a1_m_per_s2, kA1), 1e-4) << m.a1_m_per_s2;
  EXPECT_LT(std::abs(m.a2_m_per_s2), 1e-4 * kA1) << m.a2_m_per_s2;
}

TEST(AdaptiveRippleFeedforward, HoldsTheLastGoodEstimateWhenBGoesBelowTheFloor) {
  // A miswired drive: the device is told -u, so the data say b = -1.433. RLS follows, but
  // the feedforward never divides by a b̂ below the floor: it keeps the last accepted θ̂.
  const double h = 4e-4;
  PmlmPlant plant(section_2_5_plant(false, false), h, 8);
  AdaptiveRippleFeedforward device(section_2_5_config(h));
  double u = 0.0;
  int rejected = 0;
  for (int k = 0; k <= 2500; ++k) {
    const double t = k * h;
    const AdaptiveFeedforwardOutput out = device.update(plant.position_m(), -u, {0.0, 0.1, 1.0});
    rejected += out.status == FeedforwardStatus::kGainEstimateRejected;
    ASSERT_TRUE(std::isfinite(out.total_V()));
    ASSERT_GE(device.applied_estimate()(1), device.config().min_gain_estimate_m_per_V_s2);
    u = 12.0 + 6.0 * std::sin(kTwoPi * 2.0 * t);
    plant.step(u);
  }
  EXPECT_LT(device.estimate()(1), -1.0);  // RLS itself found the (negative) gain
  EXPECT_GT(rejected, 2000);
  EXPECT_NE(device.applied_estimate()(1), device.estimate()(1));
}

TEST(AdaptiveRippleFeedforward, NonFiniteInputRepeatsTheLastOutput) {
  AdaptiveRippleFeedforward device(section_2_5_config(4e-4));
  const AdaptiveFeedforwardOutput good = device.update(0.0, 0.0, {0.0, 0.1, 1.0});
  const Eigen::Vector4d before = device.estimate();
  const double nan = std::nan("");
  for (const AdaptiveFeedforwardOutput& bad :
       {device.update(nan, 0.0, {0.0, 0.1, 1.0}), device.update(0.0, nan, {0.0, 0.1, 1.0}),
        device.update(0.0, 0.0, {0.0, nan, 1.0})}) {
    EXPECT_EQ(bad.status, FeedforwardStatus::kNonFiniteInput);
    EXPECT_DOUBLE_EQ(bad.total_V(), good.total_V());
  }
  EXPECT_EQ(device.estimate(), before);
}

TEST(AdaptiveRippleFeedforward, RejectsABadConfiguration) {
  const auto with = [](auto change) {
    AdaptiveRippleFeedforwardConfig c = section_2_5_config(4e-4);
    change(c);
    return c;
  };
  using C = AdaptiveRippleFeedforwardConfig;
  EXPECT_THROW(AdaptiveRippleFeedforward(with([](C& c) { c.sample_time_s = 0.0; })), std::invalid_argument);
  EXPECT_THROW(AdaptiveRippleFeedforward(with([](C& c) { c.ripple_spatial_frequency_per_m = -14.3; })),
               std::invalid_argument);
  EXPECT_THROW(AdaptiveRippleFeedforward(with([](C& c) { c.min_gain_estimate_m_per_V_s2 = 0.0; })),
               std::invalid_argument);
  EXPECT_THROW(AdaptiveRippleFeedforward(with([](C& c) { c.initial_estimate(1) = 0.0; })), std::invalid_argument);
  EXPECT_THROW(AdaptiveRippleFeedforward(with([](C& c) { c.initial_covariance(0, 0) = -1.0; })),
               std::invalid_argument);
  EXPECT_THROW(AdaptiveRippleFeedforward(with([](C& c) { c.filter.c1_per_s = 0.0; })), std::invalid_argument);
  EXPECT_NO_THROW(AdaptiveRippleFeedforward(section_2_5_config(4e-4)));
}

TEST(AdaptiveRippleFeedforward, SectionTwoFiveNominalSimulation) {
  // Section 2.5: reduced model, 8 N ripple, θ̂(0) = [0 1 0 0], P(0) = 1e5 I, (2.29) once.
  // Thesis: â = 176.259, b̂ = 1.433, Â1 = 1.481, Â2 = 0, error reduced by "order of 10^-2".
  // Measured (2.5 kHz): â = 175.87, b̂ = 1.4298, Â1 = 1.4782 — all 0.22 % low, the pull of
  // P(0)⁻¹ towards θ̂(0) on the weakly excited common-scale direction of θ after one 3 s
  // move (it shrinks with more data: larger P(0), faster sampling, or more moves);
  // e_MAX 335.9 → 3.9 µm (86×), e_RMS 199.0 → 1.07 µm (186×).
  Scenario s;
  s.adaptive = false;
  const Outcome pid = simulate(s);
  s.adaptive = true;
  const Outcome adaptive = simulate(s);
  EXPECT_EQ(adaptive.statuses_not_ok, 0);
  EXPECT_LT(relative_error(adaptive.estimate(0), kA), 5e-3) << adaptive.estimate(0);
  EXPECT_LT(relative_error(adaptive.estimate(1), kB), 5e-3) << adaptive.estimate(1);
  EXPECT_LT(relative_error(adaptive.estimate(2), kA1), 5e-3) << adaptive.estimate(2);
  EXPECT_LT(std::abs(adaptive.estimate(3)), 1e-3) << adaptive.estimate(3);
  EXPECT_GT(pid.error_um.e_max, 100.0);  // PID alone: hundreds of µm
  EXPECT_GT(pid.error_um.e_max / adaptive.error_um.e_max, 50.0)
      << pid.error_um.e_max << " vs " << adaptive.error_um.e_max;
  EXPECT_GT(pid.error_um.e_rms / adaptive.error_um.e_rms, 100.0)
      << pid.error_um.e_rms << " vs " << adaptive.error_um.e_rms;
}

TEST(AdaptiveRippleFeedforward, RepeatingTheMoveCompletesConvergence) {
  // There and back (6 s): the second move runs on converged estimates (e_MAX 0.16 µm) and
  // the estimates move to within 0.12 % of the truth.
  Scenario s;
  s.moves = 2;
  const Outcome o = simulate(s);
  EXPECT_EQ(o.statuses_not_ok, 0);
  EXPECT_LT(o.last_move_error_um.e_max, 0.5) << o.last_move_error_um.e_max;
  EXPECT_LT(relative_error(o.estimate(0), kA), 1.5e-3) << o.estimate(0);
  EXPECT_LT(relative_error(o.estimate(1), kB), 1.5e-3) << o.estimate(1);
  EXPECT_LT(relative_error(o.estimate(2), kA1), 1.5e-3) << o.estimate(2);
}

TEST(AdaptiveRippleFeedforward, InitialCovarianceMustBeSufficientlyLarge) {
  // "P(0) should be positive definite and sufficiently large" (2.4.2). Measured at 2.5 kHz
  // after one move: P(0) = 1e7 I leaves â, b̂, Â1 0.005 % low (1e5 I: 0.22 %); 1e3 I is too
  // small: early on b̂ dips below the 0.1 floor, the guard holds a poor estimate for ~0.6 s
  // and the move ends 17 % low with e_MAX ≈ 440 µm, worse than PID alone.
  Scenario s;
  s.initial_covariance = 1e7;
  const Outcome large = simulate(s);
  EXPECT_EQ(large.statuses_not_ok, 0);
  EXPECT_LT(relative_error(large.estimate(0), kA), 5e-4) << large.estimate(0);
  EXPECT_LT(relative_error(large.estimate(1), kB), 5e-4) << large.estimate(1);
  EXPECT_LT(relative_error(large.estimate(2), kA1), 5e-4) << large.estimate(2);
  EXPECT_LT(large.error_um.e_max, 3.9);
  s.initial_covariance = 1e3;
  const Outcome small = simulate(s);
  EXPECT_GT(small.gain_rejections, 0);
  EXPECT_EQ(small.rls_rejections, 0);
  EXPECT_GT(relative_error(small.estimate(1), kB), 0.05) << small.estimate(1);
}

TEST(AdaptiveRippleFeedforward, SectionTwoFiveRobustnessSimulation) {
  // The four disturbances of section 2.5: full electrical model (L = 17.4 mH), measurement
  // noise (1 µm encoder grid + 1 µm RMS white noise), the two-harmonic ripple (2.30), and a
  // model periodicity of 0.015 /mm. Thesis: error still reduced by "order of 10^-1".
  // Measured: e_MAX 336.1 → 23.2 µm (14.5×), e_RMS 199.0 → 8.42 µm (23.6×). The estimates are
  // NOT near a, b, A1: with the wrong periodicity they settle near â ≈ 20, b̂ ≈ 0.163,
  // while â/b̂ stays at K_e = 123, which keeps the velocity feedforward right.
  Scenario s;
  s.electrical_dynamics = true;
  s.second_harmonic = true;
  s.encoder_resolution_m = 1e-6;
  s.noise_sigma_m = 1e-6;
  s.adaptive = false;
  const Outcome pid = simulate(s);
  s.adaptive = true;
  s.model_frequency_per_mm = 0.015;
  const Outcome adaptive = simulate(s);
  EXPECT_EQ(adaptive.rls_rejections, 0);
  EXPECT_GT(pid.error_um.e_max / adaptive.error_um.e_max, 10.0)
      << pid.error_um.e_max << " vs " << adaptive.error_um.e_max;
  EXPECT_GT(pid.error_um.e_rms / adaptive.error_um.e_rms, 10.0)
      << pid.error_um.e_rms << " vs " << adaptive.error_um.e_rms;
  EXPECT_NEAR(adaptive.estimate(0) / adaptive.estimate(1), 123.0, 0.02 * 123.0);
}
