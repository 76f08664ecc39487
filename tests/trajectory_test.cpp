#include "learning/trajectory.hpp"

#include <gtest/gtest.h>

using iterum::learning::MinimumJerkTrajectory;

TEST(MinimumJerkTrajectory, EquationTwoTwentyNine) {
  const MinimumJerkTrajectory t(0.0, 0.3, 3.0, true);
  EXPECT_DOUBLE_EQ(t.period_s(), 6.0);
  EXPECT_DOUBLE_EQ(t.at(0).position_m, 0.0);
  // tau = 1/2: 10/8 - 15/16 + 6/32 = 1/2 of the travel; peak velocity 30/16 * 0.3/3.
  EXPECT_NEAR(t.at(1.5).position_m, 0.15, 1e-15);
  EXPECT_NEAR(t.at(1.5).velocity_m_s, 0.1875, 1e-15);
  EXPECT_NEAR(t.at(1.5).acceleration_m_s2, 0.0, 1e-15);
  // tau = 1/4: 10/64 - 15/256 + 6/1024 = 0.103515625
  EXPECT_NEAR(t.at(0.75).position_m, 0.3 * 0.103515625, 1e-15);
  EXPECT_NEAR(t.at(3.0).position_m, 0.3, 1e-15);
  EXPECT_NEAR(t.at(3.0).velocity_m_s, 0.0, 1e-15);
}

TEST(MinimumJerkTrajectory, ReturnsAlongTheMirroredPath) {
  const MinimumJerkTrajectory t(0.0, 0.3, 3.0, true);
  for (double s : {0.3, 1.1, 2.2, 2.9}) {
    EXPECT_NEAR(t.at(3.0 + s).position_m, 0.3 - t.at(s).position_m, 1e-15);
    EXPECT_NEAR(t.at(3.0 + s).velocity_m_s, -t.at(s).velocity_m_s, 1e-15);
  }
  EXPECT_NEAR(t.at(6.0).position_m, 0.0, 1e-15);
}

TEST(MinimumJerkTrajectory, VelocityIsTheDerivativeOfPosition) {
  const MinimumJerkTrajectory t(0.1, -0.05, 0.7, false);
  const double dt = 1e-6;
  for (double s : {0.05, 0.2, 0.5, 0.69}) {
    EXPECT_NEAR((t.at(s + dt).position_m - t.at(s - dt).position_m) / (2 * dt), t.at(s).velocity_m_s, 1e-8);
    EXPECT_NEAR((t.at(s + dt).velocity_m_s - t.at(s - dt).velocity_m_s) / (2 * dt), t.at(s).acceleration_m_s2, 1e-6);
  }
  EXPECT_DOUBLE_EQ(t.at(5.0).position_m, 0.05);
}
