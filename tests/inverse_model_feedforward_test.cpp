#include "learning/inverse_model_feedforward.hpp"

#include <gtest/gtest.h>

using namespace iterum::learning;

TEST(InverseModelFeedforward, InvertsTwoTen) {
  const LinearMotorModel m{176.2566, 1.433};
  // u = (x'' + a x') / b
  EXPECT_NEAR(inverse_model_feedforward_V(m, 0.1, 2.0), (2.0 + 17.62566) / 1.433, 1e-12);
  EXPECT_DOUBLE_EQ(inverse_model_feedforward_V(m, 0.0, 0.0), 0.0);
}
