#include "plant/pmlm_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

using iterum::plant::PmlmParameters;
using iterum::plant::PmlmPlant;
using iterum::plant::PmlmState;

namespace {
PmlmParameters table_2_1() { return PmlmParameters{}; }  // defaults are Table 2.1
}  // namespace

TEST(PmlmPlant, DerivativeIsTheReducedModel) {
  // (2.10): x'' = -a x' + b u with a = K_f K_e/(R M) = 176.2566, b = K_f/(R M) = 1.4330
  const PmlmPlant p(table_2_1(), 1e-3, 1);
  const PmlmState d = p.derivative({0.0, 0.1, 0.0}, 2.0);
  const double a = 130.0 * 123.0 / (16.8 * 5.4), b = 130.0 / (16.8 * 5.4);
  EXPECT_NEAR(a, 176.2566, 1e-4);
  EXPECT_NEAR(b, 1.4330, 1e-4);
  EXPECT_DOUBLE_EQ(d.position_m, 0.1);
  EXPECT_NEAR(d.velocity_m_s, -a * 0.1 + b * 2.0, 1e-12);
}

TEST(PmlmPlant, FrictionAndRippleOfSection3_4) {
  PmlmParameters prm = table_2_1();
  prm.coulomb_friction_N = 10;
  prm.viscous_friction_N_s_per_m = 10;
  prm.ripple_harmonics = 1;
  prm.ripple[0] = {8.5, 0.0712, 0.0};
  const PmlmPlant p(prm, 1e-3, 1);
  EXPECT_DOUBLE_EQ(p.friction_force_N(0.5), 15.0);    // (10 + 10*0.5) sign(+)
  EXPECT_DOUBLE_EQ(p.friction_force_N(-0.2), -12.0);  // (10 + 10*0.2) sign(-)
  EXPECT_DOUBLE_EQ(p.friction_force_N(0.0), 0.0);     // sign(0) = 0
  EXPECT_NEAR(p.ripple_force_N(0.0712 / 4), 8.5, 1e-12);  // a quarter period: the crest
  EXPECT_NEAR(p.ripple_force_N(0.0712), 0.0, 1e-12);
}

TEST(PmlmPlant, Rk4MatchesTheAnalyticStepResponse) {
  // Constant u from rest, no friction or ripple: v(t) = (b u / a)(1 - exp(-a t)).
  const double h = 4e-4;
  PmlmPlant p(table_2_1(), h, 8);
  const double a = 130.0 * 123.0 / (16.8 * 5.4), b = 130.0 / (16.8 * 5.4), u = 1.0;
  for (int k = 0; k < 250; ++k) p.step(u);
  const double t = 250 * h;
  const double v = b * u / a * (1 - std::exp(-a * t));
  const double x = b * u / a * (t - (1 - std::exp(-a * t)) / a);
  EXPECT_NEAR(p.state().velocity_m_s, v, 1e-10);
  EXPECT_NEAR(p.position_m(), x, 1e-12);
}

TEST(PmlmPlant, ElectricalModelSettlesToTheReducedOne) {
  // With L, the current lags the voltage by tau_e = L/R ~ 1.03 ms; after 50 ms the two
  // models differ by far less than a micrometre per ms of lag.
  PmlmParameters full = table_2_1();
  full.electrical_dynamics = true;
  PmlmPlant pf(full, 1e-4, 4), pr(table_2_1(), 1e-4, 4);
  for (int k = 0; k < 500; ++k) {
    pf.step(1.0);
    pr.step(1.0);
  }
  EXPECT_NEAR(full.inductance_H / full.resistance_ohm, 1.036e-3, 1e-5);
  EXPECT_NEAR(pf.state().velocity_m_s, pr.state().velocity_m_s, 0.01 * pr.state().velocity_m_s);
  // Both currents decay as the back EMF balances the input (stall current u/R = 60 mA).
  EXPECT_NEAR(pf.state().current_A, pr.state().current_A, 1e-3 * 1.0 / full.resistance_ohm);
}

TEST(PmlmPlant, RejectsNonPhysicalParameters) {
  PmlmParameters bad = table_2_1();
  bad.mass_kg = 0;
  EXPECT_THROW(PmlmPlant(bad, 1e-3, 1), std::invalid_argument);
  EXPECT_THROW(PmlmPlant(table_2_1(), 0.0, 1), std::invalid_argument);
  EXPECT_THROW(PmlmPlant(table_2_1(), 1e-3, 0), std::invalid_argument);
}
