#include "learning/pid_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "plant/pmlm_plant.hpp"

using iterum::learning::PidController;
using iterum::learning::PidGains;
using iterum::learning::PidOutput;
using iterum::learning::PidStatus;

TEST(PidController, GainsArePerMicrometre) {
  PidController c(PidGains::section_2_6(), 4e-4);
  // e = 10 µm: P = 0.045·10, I = 0.035·(4e-4·10), no derivative on the first sample.
  PidOutput u0 = c.update(10e-6, 0.0);
  EXPECT_EQ(u0.status, PidStatus::kOk);
  EXPECT_NEAR(u0.voltage_V, 0.45 + 0.00014, 1e-12);
  // e = 12 µm: P = 0.54, I = 0.035·(4e-4·22) = 0.000308, D = 0.0001·(2 µm / 0.4 ms) = 0.5
  EXPECT_NEAR(c.update(12e-6, 0.0).voltage_V, 0.54 + 0.000308 + 0.5, 1e-9);
  EXPECT_NEAR(c.integral_um_s(), 4e-4 * 22, 1e-15);
  c.reset();
  EXPECT_NEAR(c.update(12e-6, 0.0).voltage_V, 0.54 + 0.035 * 4e-4 * 12, 1e-12);
}

TEST(PidController, NonFiniteInputRepeatsTheLastOutput) {
  PidController c({1.0, 0.0, 0.0}, 1e-3);
  EXPECT_NEAR(c.update(3e-6, 0.0).voltage_V, 3.0, 1e-12);
  const PidOutput bad = c.update(std::nan(""), 0.0);
  EXPECT_EQ(bad.status, PidStatus::kNonFiniteInput);
  EXPECT_NEAR(bad.voltage_V, 3.0, 1e-12);
  EXPECT_NEAR(c.update(5e-6, 0.0).voltage_V, 5.0, 1e-12);
}

TEST(PidController, SectionTwoSixGainsStabiliseTheReducedModel) {
  // Per µm, the gains are K_p = 4.5e4 V/m, K_i = 3.5e4 V/(m s), K_d = 100 V s/m; with
  // (2.10) the loop (2.20) has s³ + (a + b K_d) s² + b K_p s + b K_i: poles ≈ -0.78 and
  // ω_n ≈ 254 rad/s, ζ ≈ 0.63 (read as per metre they would give ω_n ≈ 0.25 rad/s).
  // A 100 µm step settles and the integral removes the slow tail.
  const double h = 4e-4;
  iterum::plant::PmlmPlant plant(iterum::plant::PmlmParameters{}, h, 8);
  PidController c(PidGains::section_2_6(), h);
  double peak_um = 0.0;
  for (int k = 0; k < 25000; ++k) {  // 10 s
    const double u = c.update(100e-6, plant.position_m()).voltage_V;
    plant.step(u);
    peak_um = std::max(peak_um, plant.position_m() * 1e6);
  }
  EXPECT_LT(peak_um, 115.0);  // measured 108.7: ζ ≈ 0.63 plus the K_d zero
  EXPECT_NEAR(plant.position_m() * 1e6, 100.0, 0.05);
}

TEST(PidController, RejectsBadGainsOrSampleTime) {
  EXPECT_THROW(PidController({-1.0, 0.0, 0.0}, 1e-3), std::invalid_argument);
  EXPECT_THROW(PidController({1.0, std::nan(""), 0.0}, 1e-3), std::invalid_argument);
  EXPECT_THROW(PidController(PidGains::section_2_6(), 0.0), std::invalid_argument);
}
