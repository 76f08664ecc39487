#include "plant/measurement_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>

using iterum::plant::MeasurementNoise;

TEST(MeasurementNoise, QuantisesToTheEncoderGrid) {
  MeasurementNoise enc({0.0, 1e-6, 1});
  EXPECT_DOUBLE_EQ(enc.measure(12.4e-6), 12e-6);
  EXPECT_DOUBLE_EQ(enc.measure(12.6e-6), 13e-6);
  MeasurementNoise none({0.0, 0.0, 1});
  EXPECT_FALSE(none.active());
  EXPECT_EQ(none.measure(0.123), 0.123);
}

TEST(MeasurementNoise, GaussianWithTheGivenSpreadAndReproducible) {
  MeasurementNoise a({2e-6, 0.0, 7}), b({2e-6, 0.0, 7}), c({2e-6, 0.0, 8});
  double sum = 0, sum2 = 0;
  const int n = 20000;
  bool differs = false;
  for (int i = 0; i < n; ++i) {
    const double x = a.measure(0.0);
    EXPECT_EQ(x, b.measure(0.0));  // same seed, same sequence
    differs |= x != c.measure(0.0);
    sum += x;
    sum2 += x * x;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / n, 0.0, 5 * 2e-6 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), 2e-6, 0.03 * 2e-6);
  EXPECT_THROW(MeasurementNoise({-1.0, 0.0, 1}), std::invalid_argument);
}
