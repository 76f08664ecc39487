#include "plant/gantry_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

using iterum::plant::GantryParameters;
using iterum::plant::GantryPlant;
using iterum::plant::PmlmParameters;
using iterum::plant::PmlmPlant;
using iterum::plant::PmlmState;

namespace {
constexpr double kH = 5e-4;

PmlmParameters motor(double ripple_phase_rad = 0.0) {
  PmlmParameters p;  // Table 2.1
  p.coulomb_friction_N = 10;
  p.viscous_friction_N_s_per_m = 10;
  p.ripple_harmonics = 1;
  p.ripple[0] = {8.5, 0.0712, ripple_phase_rad};
  return p;
}

GantryParameters beam() {
  GantryParameters g;
  g.beam_length_m = 0.6;
  g.beam_mass_kg = 4.0;
  g.beam_inertia_kg_m2 = 4.0 * 0.36 / 12;
  g.load_mass_kg = 2.0;
  g.load_position_m = 0.15;
  g.yaw_stiffness_N_m_per_rad = 2e5;
  g.yaw_damping_N_m_s_per_rad = 50;
  return g;
}

double u1(int k) { return 20.0 * std::sin(0.004 * k) + 3.0; }
double u2(int k) { return 15.0 * std::cos(0.003 * k) - 1.0; }
}  // namespace

// No beam: the two carriages are two PMLMs of (3.10), each with its own ripple.
TEST(GantryPlant, WithoutBeamTheAxesAreIndependentPmlms) {
  GantryParameters g;
  g.beam_length_m = 0.6;
  GantryPlant gantry({motor(0.0), motor(1.3)}, g, kH, 4);
  PmlmPlant a(motor(0.0), kH, 4), b(motor(1.3), kH, 4);
  for (int k = 0; k < 4000; ++k) {
    gantry.step({u1(k), u2(k)});
    a.step(u1(k));
    b.step(u2(k));
  }
  EXPECT_NEAR(gantry.position_m(0), a.position_m(), 1e-12);
  EXPECT_NEAR(gantry.position_m(1), b.position_m(), 1e-12);
  EXPECT_NEAR(gantry.state(1).velocity_m_s, b.state().velocity_m_s, 1e-11);
  EXPECT_GT(std::abs(gantry.position_m(0) - gantry.position_m(1)), 1e-3);  // they did run apart
  EXPECT_DOUBLE_EQ(gantry.yaw_frequency_rad_s(), 0.0);
}

// Symmetric axes, a centred load, the same voltage: no skew, and each axis carries half the
// beam and load: a PMLM of mass m + m_B / 2, whatever the flexure.
TEST(GantryPlant, SymmetricGantryIsOnePmlmCarryingHalfTheBeam) {
  GantryParameters g = beam();
  g.load_position_m = 0.0;
  GantryPlant gantry({motor(), motor()}, g, kH, 4);
  PmlmParameters half = motor();
  half.mass_kg += (g.beam_mass_kg + g.load_mass_kg) / 2;
  PmlmPlant one(half, kH, 4);
  for (int k = 0; k < 4000; ++k) {
    gantry.step({u1(k), u1(k)});
    one.step(u1(k));
  }
  EXPECT_EQ(gantry.position_m(0), gantry.position_m(1));
  EXPECT_NEAR(gantry.position_m(0), one.position_m(), 1e-12);
}

// A rigid beam (k_θ -> ∞): the carriages stay together and move as one mass m1 + m2 + m_B
// under F1 + F2, i.e. one PMLM of half that mass under the mean voltage (linear motors).
TEST(GantryPlant, StiffFlexureIsOneRigidBody) {
  PmlmParameters m;  // linear: no friction, no ripple
  GantryParameters g = beam();
  g.yaw_stiffness_N_m_per_rad = 2e8;  // yaw mode at ~2 kHz...
  g.yaw_damping_N_m_s_per_rad = 2e4;
  GantryPlant gantry({m, m}, g, kH, 64);  // ...resolved by 8 us substeps
  PmlmParameters rigid = m;
  rigid.mass_kg = (2 * m.mass_kg + g.beam_mass_kg + g.load_mass_kg) / 2;
  PmlmPlant one(rigid, kH, 64);
  double worst_skew = 0.0;
  for (int k = 0; k < 4000; ++k) {
    gantry.step({u1(k), u2(k)});
    one.step((u1(k) + u2(k)) / 2);
    worst_skew = std::max(worst_skew, std::abs(gantry.position_m(0) - gantry.position_m(1)));
  }
  const double mean = (gantry.position_m(0) + gantry.position_m(1)) / 2;
  const double travel = std::abs(one.position_m());
  EXPECT_GT(travel, 0.02);
  EXPECT_LT(worst_skew, 1e-5 * travel);
  // The mean is the centre between the rails, the rigid body's reference point is its mass
  // centre: they differ by c_G θ, of the skew's order.
  EXPECT_NEAR(mean, one.position_m(), 1e-5 * travel);
}

// The static split: the force each axis needs to accelerate the gantry without yaw is the
// lever rule, M [a a]ᵀ = (m_i + m_B (1/2 ± c_G / L)) a; a load over axis 1 on a massless beam
// is carried by axis 1 alone.
TEST(GantryPlant, LoadSplitsByTheLeverRule) {
  PmlmParameters m;
  m.back_emf_V_s_per_m = 0.0;  // F = K_f u / R exactly
  GantryParameters g;
  g.beam_length_m = 0.6;
  g.load_mass_kg = 3.0;
  g.load_position_m = 0.3;  // over axis 1
  GantryPlant over_axis_1({m, m}, g, kH, 1);
  EXPECT_NEAR(over_axis_1.mass_matrix()(0, 0), m.mass_kg + 3.0, 1e-12);
  EXPECT_NEAR(over_axis_1.mass_matrix()(1, 1), m.mass_kg, 1e-12);
  EXPECT_NEAR(over_axis_1.mass_matrix()(0, 1), 0.0, 1e-12);

  g = beam();  // beam and load, the load a quarter of the way towards axis 1
  const GantryPlant p({m, m}, g, kH, 1);
  const double m_B = g.beam_mass_kg + g.load_mass_kg, c_G = g.load_mass_kg * g.load_position_m / m_B;
  const double a = 2.0;  // m/s^2
  const double f1 = (m.mass_kg + m_B * (0.5 + c_G / g.beam_length_m)) * a;
  const double f2 = (m.mass_kg + m_B * (0.5 - c_G / g.beam_length_m)) * a;
  EXPECT_NEAR(p.mass_matrix().row(0).sum() * a, f1, 1e-12);
  EXPECT_NEAR(p.mass_matrix().row(1).sum() * a, f2, 1e-12);
  EXPECT_GT(f1, f2);  // the load's side pulls more
  const double gain = m.force_constant_N_per_A / m.resistance_ohm;
  const auto d = p.derivative({PmlmState{}, PmlmState{}}, {f1 / gain, f2 / gain});
  EXPECT_NEAR(d[0].velocity_m_s, a, 1e-12);
  EXPECT_NEAR(d[1].velocity_m_s, a, 1e-12);  // no yaw acceleration
  // Equal forces instead yaw the beam: the lighter side leads.
  const auto e = p.derivative({PmlmState{}, PmlmState{}}, {(f1 + f2) / 2 / gain, (f1 + f2) / 2 / gain});
  EXPECT_LT(e[0].velocity_m_s, e[1].velocity_m_s);
}

// The yaw mode: symmetric and centred, ω² = 2 k_θ / (m L² + 2 J_G); a free skew oscillates so.
TEST(GantryPlant, YawModeFrequency) {
  PmlmParameters m;
  m.back_emf_V_s_per_m = 0.0;  // no electrical damping: a free oscillation
  GantryParameters g = beam();
  g.load_position_m = 0.0;
  g.yaw_damping_N_m_s_per_rad = 0.0;
  GantryPlant p({m, m}, g, 1e-5, 4);
  const double L = g.beam_length_m, J = g.beam_inertia_kg_m2;  // J_G = J_b: the load sits at the centre
  const double w = std::sqrt(2 * g.yaw_stiffness_N_m_per_rad / (m.mass_kg * L * L + 2 * J));
  EXPECT_NEAR(p.yaw_frequency_rad_s(), w, 1e-9 * w);
  p.reset({PmlmState{1e-4, 0.0, 0.0}, PmlmState{-1e-4, 0.0, 0.0}});
  int crossings = 0;
  double first = -1, last = -1, prev = p.position_m(0) - p.position_m(1);
  for (int k = 1; k <= 20000; ++k) {  // 0.2 s
    p.step({0.0, 0.0});
    const double s = p.position_m(0) - p.position_m(1);
    if ((s > 0) != (prev > 0)) {
      const double t = (k - 1 + prev / (prev - s)) * 1e-5;
      if (first < 0) first = t;
      last = t;
      ++crossings;
    }
    prev = s;
  }
  ASSERT_GE(crossings, 10);
  const double period = 2 * (last - first) / (crossings - 1);
  EXPECT_NEAR(period, 2 * M_PI / w, 1e-3 * 2 * M_PI / w);
  EXPECT_NEAR(p.position_m(0) + p.position_m(1), 0.0, 1e-15);  // the mean stays put
}

TEST(GantryPlant, RefusesNonPhysicalParameters) {
  GantryParameters g = beam();
  g.load_position_m = 0.31;
  EXPECT_THROW(GantryPlant({motor(), motor()}, g, kH, 1), std::invalid_argument);
  g = beam();
  g.yaw_stiffness_N_m_per_rad = -1;
  EXPECT_THROW(GantryPlant({motor(), motor()}, g, kH, 1), std::invalid_argument);
  g = beam();
  g.beam_length_m = 0;
  EXPECT_THROW(GantryPlant({motor(), motor()}, g, kH, 1), std::invalid_argument);
  PmlmParameters electrical = motor();
  electrical.electrical_dynamics = true;
  EXPECT_THROW(GantryPlant({electrical, motor()}, beam(), kH, 1), std::invalid_argument);
}
