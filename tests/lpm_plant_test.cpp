#include "plant/lpm_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

using iterum::plant::LpmParameters;
using iterum::plant::LpmPlant;
using iterum::plant::LpmState;

namespace {
LpmParameters linear_only() {
  LpmParameters p;
  p.coulomb_friction_N = 0.0;
  p.viscous_friction_N_s_per_m = 0.0;
  p.ripple_amplitude_N = 0.0;
  return p;
}
}  // namespace

TEST(LpmPlant, DefaultsAreSection4_3AndTable4_1) {
  const LpmParameters p;
  EXPECT_DOUBLE_EQ(p.mass_kg, 5.4);  // (4.14)
  EXPECT_DOUBLE_EQ(p.damping_N_s_per_m, 35.1);
  EXPECT_DOUBLE_EQ(p.force_gain_N_per_V, 8.1);
  EXPECT_DOUBLE_EQ(p.coulomb_friction_N, 3.0);  // section 4.3: f_c = 3 N, f_v = 10
  EXPECT_DOUBLE_EQ(p.viscous_friction_N_s_per_m, 10.0);
  EXPECT_DOUBLE_EQ(p.ripple_amplitude_N, 3.0);  // (4.15): 3 sin(2π x / 71200 µm)
  EXPECT_DOUBLE_EQ(p.ripple_period_m, 71200e-6);
  EXPECT_DOUBLE_EQ(p.travel_m, 0.2);  // Table 4.1
  EXPECT_DOUBLE_EQ(p.max_velocity_m_s, 0.25);
  EXPECT_DOUBLE_EQ(p.resolution_m, 0.1e-6);
  EXPECT_DOUBLE_EQ(p.max_output_force_N, 40.0);
  EXPECT_FALSE(p.limit_output_force);
  EXPECT_DOUBLE_EQ(p.measurement_noise_std_m, 0.0);
}

TEST(LpmPlant, DerivativeIsModel4_14ByHand) {
  const LpmPlant p(LpmParameters{}, 1e-3, 1);
  // x at a quarter ripple period (f_ripple = +3 N), v = 0.1 m/s, u = 2 V:
  // 5.4 a = -35.1(0.1) + 8.1(2) - (3 + 10(0.1)) - 3 = -3.51 + 16.2 - 4 - 3 = 5.69 N
  const LpmState d = p.derivative({0.0712 / 4, 0.1}, 2.0);
  EXPECT_DOUBLE_EQ(d.position_m, 0.1);
  EXPECT_NEAR(d.velocity_m_s, 5.69 / 5.4, 1e-12);
  // Moving backwards at 0.2 m/s past x = 3/4 period (f_ripple = -3 N), u = -1 V:
  // 5.4 a = 7.02 - 8.1 + (3 + 2) + 3 = 6.92 N
  EXPECT_NEAR(p.derivative({0.0712 * 0.75, -0.2}, -1.0).velocity_m_s, 6.92 / 5.4, 1e-12);
}

TEST(LpmPlant, FrictionAndRippleTerms) {
  const LpmPlant p(LpmParameters{}, 1e-3, 1);
  EXPECT_DOUBLE_EQ(p.friction_force_N(0.5), 8.0);    // (3 + 10·0.5) sign(+), (3.55)
  EXPECT_DOUBLE_EQ(p.friction_force_N(-0.2), -5.0);  // (3 + 10·0.2) sign(-)
  EXPECT_DOUBLE_EQ(p.friction_force_N(0.0), 0.0);    // sign(0) = 0
  EXPECT_NEAR(p.ripple_force_N(0.0712 / 4), 3.0, 1e-12);  // crest of (4.15)
  EXPECT_NEAR(p.ripple_force_N(0.0712 * 0.75), -3.0, 1e-12);
  EXPECT_NEAR(p.ripple_force_N(0.0712), 0.0, 1e-12);
  EXPECT_NEAR(p.ripple_force_N(0.0712 / 12), 1.5, 1e-12);  // sin(π/6) = 1/2
}

TEST(LpmPlant, Rk4MatchesTheAnalyticStepResponse) {
  // Linear part only, constant u from rest: v = (k u / c)(1 - exp(-c t / M)).
  const double h = 1e-3, M = 5.4, c = 35.1, k = 8.1, u = 0.5;
  LpmPlant p(linear_only(), h, 4);
  for (int i = 0; i < 300; ++i) p.step(u);
  const double t = 300 * h, tau = M / c, vinf = k * u / c;
  EXPECT_NEAR(p.state().velocity_m_s, vinf * (1 - std::exp(-t / tau)), 1e-12);
  EXPECT_NEAR(p.position_m(), vinf * (t - tau * (1 - std::exp(-t / tau))), 1e-13);
}

TEST(LpmPlant, CoulombFrictionHoldsTheStageBelowBreakaway) {
  // Ripple off. 8.1 u = 2.43 N < f_c = 3 N: with sign(0) = 0 the model has no stiction, so
  // v chatters around 0 from one RK4 step to the next and the stage only creeps (~1 µm in
  // 0.2 s, an artefact of fixed-step integration of the discontinuous (3.55), as in
  // PmlmPlant). At 4.05 N it moves as M v' = 1.05 N - (35.1 + 10) v from rest:
  // v∞ = 1.05/45.1 m/s, τ = 5.4/45.1 s, x = v∞ (t - τ (1 - exp(-t/τ))).
  LpmParameters prm;
  prm.ripple_amplitude_N = 0.0;
  LpmPlant weak(prm, 1e-4, 4), strong(prm, 1e-4, 4);
  for (int i = 0; i < 2000; ++i) {
    weak.step(0.3);
    strong.step(0.5);
  }
  const double vinf = 1.05 / 45.1, tau = 5.4 / 45.1, t = 0.2;
  // To 0.3 µm (1e-4 relative): the very first RK4 stage sees v = 0, sign(0) = 0, and so
  // no friction for a fraction of a sub-step.
  EXPECT_NEAR(strong.position_m(), vinf * (t - tau * (1 - std::exp(-t / tau))), 3e-7);
  EXPECT_LT(std::abs(weak.position_m()), 1e-3 * strong.position_m());
}

TEST(LpmPlant, OptionalForceLimitOfTable4_1) {
  LpmParameters lim;
  lim.limit_output_force = true;
  const LpmPlant free_plant(LpmParameters{}, 1e-3, 1), limited(lim, 1e-3, 1);
  EXPECT_DOUBLE_EQ(free_plant.drive_force_N(10.0), 81.0);
  EXPECT_DOUBLE_EQ(limited.drive_force_N(10.0), 40.0);
  EXPECT_DOUBLE_EQ(limited.drive_force_N(-10.0), -40.0);
  EXPECT_DOUBLE_EQ(limited.drive_force_N(2.0), 16.2);
}

TEST(LpmPlant, MeasurementNoiseIsSeededAndOnlyOnTheReport) {
  LpmParameters noisy;
  noisy.measurement_noise_std_m = 0.1e-6;
  noisy.noise_seed = 7;
  LpmPlant a(noisy, 1e-3, 1), b(noisy, 1e-3, 1), clean(LpmParameters{}, 1e-3, 1);
  noisy.noise_seed = 8;
  LpmPlant c(noisy, 1e-3, 1);
  double sum = 0, sum_sq = 0;
  bool c_differs = false;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double u = 1.0 * std::sin(0.01 * k);
    a.step(u);
    b.step(u);
    c.step(u);
    clean.step(u);
    EXPECT_EQ(a.measured_position_m(), b.measured_position_m());  // same seed, same stream
    EXPECT_EQ(a.position_m(), clean.position_m());                // dynamics untouched
    EXPECT_EQ(clean.measured_position_m(), clean.position_m());   // σ = 0: exact
    c_differs = c_differs || c.measured_position_m() != a.measured_position_m();
    const double w = a.measurement_noise_m();
    EXPECT_NEAR(a.measured_position_m() - a.position_m(), w, 1e-18);
    sum += w;
    sum_sq += w * w;
  }
  EXPECT_TRUE(c_differs);
  const double mean = sum / n, sd = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * 0.1e-6 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.1e-6, 0.03 * 0.1e-6);
}

TEST(LpmPlant, QuantisedReportIsInEncoderCounts) {
  LpmParameters q;
  q.quantise_measurement = true;
  LpmPlant p(q, 1e-3, 1);
  p.reset({12.34567e-6, 0.0});
  EXPECT_NEAR(p.measured_position_m(), 12.3e-6, 1e-15);  // 0.1 µm counts, Table 4.1
  EXPECT_DOUBLE_EQ(p.position_m(), 12.34567e-6);
}

TEST(LpmPlant, RejectsNonPhysicalParameters) {
  auto with = [](auto edit) {
    LpmParameters p;
    edit(p);
    return p;
  };
  EXPECT_THROW(LpmPlant(with([](LpmParameters& p) { p.mass_kg = 0; }), 1e-3, 1), std::invalid_argument);
  EXPECT_THROW(LpmPlant(with([](LpmParameters& p) { p.force_gain_N_per_V = -1; }), 1e-3, 1), std::invalid_argument);
  EXPECT_THROW(LpmPlant(with([](LpmParameters& p) { p.damping_N_s_per_m = -1; }), 1e-3, 1), std::invalid_argument);
  EXPECT_THROW(LpmPlant(with([](LpmParameters& p) { p.coulomb_friction_N = -1; }), 1e-3, 1), std::invalid_argument);
  EXPECT_THROW(LpmPlant(with([](LpmParameters& p) { p.ripple_period_m = 0; }), 1e-3, 1), std::invalid_argument);
  EXPECT_THROW(LpmPlant(with([](LpmParameters& p) { p.measurement_noise_std_m = -1e-9; }), 1e-3, 1),
               std::invalid_argument);
  EXPECT_THROW(LpmPlant(with([](LpmParameters& p) { p.ripple_amplitude_N = NAN; }), 1e-3, 1), std::invalid_argument);
  EXPECT_THROW(LpmPlant(with([](LpmParameters& p) {
                 p.limit_output_force = true;
                 p.max_output_force_N = 0;
               }),
                        1e-3, 1),
               std::invalid_argument);
  EXPECT_THROW(LpmPlant(LpmParameters{}, 0.0, 1), std::invalid_argument);
  EXPECT_THROW(LpmPlant(LpmParameters{}, 1e-3, 0), std::invalid_argument);
}
