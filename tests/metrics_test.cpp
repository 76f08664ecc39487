#include "learning/metrics.hpp"

#include <gtest/gtest.h>

TEST(TrackingMetrics, MaxAndRms) {
  Eigen::VectorXd e(4);
  e << 3, -4, 0, 1;
  const auto m = iterum::learning::tracking_metrics(e);
  EXPECT_DOUBLE_EQ(m.e_max, 4.0);
  EXPECT_DOUBLE_EQ(m.e_rms, std::sqrt((9.0 + 16.0 + 0.0 + 1.0) / 4.0));
  EXPECT_DOUBLE_EQ(iterum::learning::tracking_metrics(Eigen::VectorXd()).e_max, 0.0);
}
