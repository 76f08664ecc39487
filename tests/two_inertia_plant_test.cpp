// The two-inertia flexible drive (plant/two_inertia_plant.hpp) against its analytic
// continuous solutions: exact zero-order hold means the samples of a held force ARE the
// continuous response at t_k, so the closed forms hold to rounding.
#include "plant/two_inertia_plant.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

using iterum::plant::MeasurementNoise;
using iterum::plant::MeasurementNoiseParameters;
using iterum::plant::TwoInertiaParameters;
using iterum::plant::TwoInertiaPlant;

namespace {
constexpr double kH = 0.001;  // 1 kHz, as the flex configs

TwoInertiaParameters undamped() {  // only the spring: energy is conserved
  TwoInertiaParameters p;
  p.coupling_damping_N_s_per_m = p.motor_damping_N_s_per_m = p.load_damping_N_s_per_m = 0.0;
  return p;
}
}  // namespace

TEST(TwoInertiaPlant, ResonanceAndAntiresonanceAreTheTextbookOnes) {
  const TwoInertiaParameters p;  // 2 kg + 2 kg, k = 1e5 N/m
  const TwoInertiaPlant plant(p, kH);
  EXPECT_DOUBLE_EQ(plant.resonance_rad_s(), std::sqrt(1e5 * (1.0 / 2 + 1.0 / 2)));  // 316.2 rad/s = 50.3 Hz
  EXPECT_DOUBLE_EQ(plant.antiresonance_rad_s(), std::sqrt(1e5 / 2));               // 223.6 rad/s = 35.6 Hz
  // Without damping A's eigenvalues are 0, 0 (rigid body) and ±j ω_r.
  const Eigen::MatrixXd a = TwoInertiaPlant::continuous_model(undamped()).A;
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(a).eigenvalues();
  double largest_imag = 0.0;
  int at_zero = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    EXPECT_NEAR(ev[i].real(), 0.0, 1e-9);
    largest_imag = std::max(largest_imag, std::abs(ev[i].imag()));
    if (std::abs(ev[i]) < 1e-6) ++at_zero;
  }
  EXPECT_EQ(at_zero, 2);
  EXPECT_NEAR(largest_imag, plant.resonance_rad_s(), 1e-9);
}

// A force step F from rest, no damping: the centre of mass accelerates at F / M, the spring's
// stretch q = x_m - x_l oscillates about F / (m_m ω_r²), so
//     x_l(t) = F t² / (2 M) - F / (M ω_r²) (1 - cos ω_r t).
TEST(TwoInertiaPlant, StepIsRigidBodyMinusTheResonance) {
  TwoInertiaParameters p = undamped();
  p.motor_mass_kg = 1.5;  // unequal masses, so the mass ratios are exercised
  p.load_mass_kg = 3.0;
  TwoInertiaPlant plant(p, kH);
  const double u = 0.4, f = p.force_gain_N_per_V * u, m = p.motor_mass_kg + p.load_mass_kg, w = plant.resonance_rad_s();
  for (int k = 1; k <= 300; ++k) {
    plant.step(u);
    const double t = k * kH;
    const double expected = f * t * t / (2 * m) - f / (m * w * w) * (1 - std::cos(w * t));
    ASSERT_NEAR(plant.output(), expected, 1e-12 + 1e-10 * std::abs(expected)) << "k = " << k;
    const double stretch = plant.state()[0] - plant.state()[2];
    ASSERT_NEAR(stretch, f / (p.motor_mass_kg * w * w) * (1 - std::cos(w * t)), 1e-13);
  }
}

// With c > 0 the centre of mass is unchanged (internal force) and the stretch is the damped
// second-order step q_ss (1 - e^{-ζωt} (cos ω_d t + ζ/√(1-ζ²) sin ω_d t)).
TEST(TwoInertiaPlant, DampedStepMatchesTheDampedMode) {
  TwoInertiaParameters p = undamped();
  p.coupling_damping_N_s_per_m = 30.0;
  TwoInertiaPlant plant(p, kH);
  const double u = 1.0, f = p.force_gain_N_per_V * u, m = 4.0, mu = 1.0, w = plant.resonance_rad_s();
  const double zeta = p.coupling_damping_N_s_per_m / (2 * std::sqrt(p.stiffness_N_per_m * mu));
  const double wd = w * std::sqrt(1 - zeta * zeta), q_ss = f / (p.motor_mass_kg * w * w);
  for (int k = 1; k <= 400; ++k) {
    plant.step(u);
    const double t = k * kH;
    const double q = q_ss * (1 - std::exp(-zeta * w * t) * (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t)));
    const double expected = f * t * t / (2 * m) - p.motor_mass_kg / m * q;
    ASSERT_NEAR(plant.output(), expected, 1e-12 + 1e-10 * std::abs(expected)) << "k = " << k;
  }
}

// An impulse I on the motor (its velocity I / m_m at t = 0): x_l(t) = I / M (t - sin(ω_r t) / ω_r).
TEST(TwoInertiaPlant, ImpulseOnTheMotorReachesTheLoadThroughTheSpring) {
  const TwoInertiaParameters p = undamped();
  TwoInertiaPlant plant(p, kH);
  const double impulse = 0.02, m = 4.0, w = plant.resonance_rad_s();
  plant.reset_state({0.0, impulse / p.motor_mass_kg, 0.0, 0.0});
  for (int k = 1; k <= 300; ++k) {
    plant.step(0.0);
    const double t = k * kH;
    ASSERT_NEAR(plant.output(), impulse / m * (t - std::sin(w * t) / w), 1e-14) << "k = " << k;
  }
}

// DC and low frequency: under a constant force the drive settles at the speed F / (b_m + b_l),
// the spring carrying the load's friction b_l v.
TEST(TwoInertiaPlant, ConstantForceSettlesAtTheViscousSpeed) {
  const TwoInertiaParameters p;  // b_m = 10, b_l = 5 N s/m
  TwoInertiaPlant plant(p, kH);
  const double u = 0.3, f = p.force_gain_N_per_V * u;
  for (int k = 0; k < 10000; ++k) plant.step(u);  // 10 s: the viscous time constant M / b is 0.27 s
  const double v = f / (p.motor_damping_N_s_per_m + p.load_damping_N_s_per_m);
  double x = 0, vl = 0;
  ASSERT_TRUE(plant.motion(x, vl));
  EXPECT_NEAR(vl, v, 1e-9);
  EXPECT_NEAR(plant.state()[1], v, 1e-9);
  EXPECT_NEAR(plant.state()[0] - plant.state()[2], p.load_damping_N_s_per_m * v / p.stiffness_N_per_m, 1e-12);
}

TEST(TwoInertiaPlant, EnergyIsConservedWithoutDampingAndDissipatedWithIt) {
  TwoInertiaPlant lossless(undamped(), kH);
  lossless.reset_state({0.001, 0.1, -0.001, -0.05});
  const double e0 = lossless.stored_energy_J();
  for (int k = 0; k < 2000; ++k) {
    lossless.step(0.0);
    ASSERT_NEAR(lossless.stored_energy_J(), e0, 1e-10 * e0);
  }
  TwoInertiaPlant lossy(TwoInertiaParameters{}, kH);
  lossy.reset_state({0.001, 0.1, -0.001, -0.05});
  double previous = lossy.stored_energy_J();
  for (int k = 0; k < 2000; ++k) {
    lossy.step(0.0);
    ASSERT_LE(lossy.stored_energy_J(), previous + 1e-15);
    previous = lossy.stored_energy_J();
  }
  EXPECT_LT(previous, 0.01 * e0);
}

TEST(TwoInertiaPlant, ForceLimitClipsAndIsReported) {
  TwoInertiaParameters p = undamped();
  p.max_force_N = 100.0;  // 2 V at 50 N/V
  TwoInertiaPlant limited(p, kH), at_limit(p, kH);
  limited.step(1.0);
  EXPECT_FALSE(limited.drive_limited());
  limited.step(2.0);  // exactly at the limit counts
  EXPECT_TRUE(limited.drive_limited());
  at_limit.step(1.0);
  at_limit.step(-7.0);  // clipped to -100 N
  TwoInertiaPlant reference(undamped(), kH);
  reference.step(1.0);
  reference.step(-2.0);
  EXPECT_TRUE(at_limit.drive_limited());
  EXPECT_EQ(at_limit.output(), reference.output());
  // The linear part has no limit and starts at rest at the origin.
  auto lin = limited.linear_part();
  EXPECT_EQ(lin->output(), 0.0);
  lin->step(5.0);
  EXPECT_FALSE(lin->drive_limited());
}

TEST(TwoInertiaPlant, ResetMotionAndStopAt) {
  TwoInertiaPlant plant(TwoInertiaParameters{}, kH, 0.05, 0.01);
  EXPECT_EQ(plant.output(), 0.05);
  for (int k = 0; k < 10; ++k) plant.step(1.0);
  double x = 0, v = 0;
  ASSERT_TRUE(plant.motion(x, v));
  EXPECT_EQ(x, plant.output());
  EXPECT_GT(v, 0.01);
  plant.stop_at(0.2);
  ASSERT_TRUE(plant.motion(x, v));
  EXPECT_EQ(x, 0.2);
  EXPECT_EQ(v, 0.0);
  EXPECT_EQ(plant.state()[0], 0.2);  // the motor too: the spring relaxed
  MeasurementNoise none(MeasurementNoiseParameters{});
  plant.reset(none);
  EXPECT_EQ(plant.output(), 0.05);
  EXPECT_EQ(plant.state()[1], 0.01);
  MeasurementNoise spread(MeasurementNoiseParameters{1e-3, 0.0, 7});
  plant.reset(spread);
  EXPECT_NE(plant.output(), 0.05);
  EXPECT_EQ(plant.state()[0], plant.state()[2]);  // one draw moves both masses
  auto copy = plant.clone();
  plant.step(0.5);
  copy->step(0.5);
  EXPECT_EQ(copy->output(), plant.output());
}

TEST(TwoInertiaPlant, RefusesNonPhysicalParameters) {
  TwoInertiaParameters p;
  p.load_mass_kg = 0.0;
  EXPECT_THROW(TwoInertiaPlant(p, kH), std::invalid_argument);
  p = TwoInertiaParameters{};
  p.coupling_damping_N_s_per_m = -1.0;
  EXPECT_THROW(TwoInertiaPlant(p, kH), std::invalid_argument);
  p = TwoInertiaParameters{};
  EXPECT_THROW(TwoInertiaPlant(p, 0.0), std::invalid_argument);
}
