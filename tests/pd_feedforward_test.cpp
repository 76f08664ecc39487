#include "learning/pd_feedforward.hpp"

#include <gtest/gtest.h>

using namespace iterum::learning;

TEST(PdFeedforward, InverseModelOfTwoTen) {
  const LinearMotorModel m{176.2566, 1.433};
  // u = (x'' + a x') / b
  EXPECT_NEAR(inverse_model_feedforward_V(m, 0.1, 2.0), (2.0 + 17.62566) / 1.433, 1e-12);
}

TEST(PdFeedforward, GainsAreInMicrometres) {
  PdFeedforwardController c({0.15, 0.00024}, 4e-4);
  // e = 10 um, first sample: no derivative yet.
  auto u0 = c.update(10e-6, 0.0, 1.0);
  EXPECT_NEAR(u0.feedback_V, 1.5, 1e-12);
  EXPECT_DOUBLE_EQ(u0.feedforward_V, 1.0);
  EXPECT_NEAR(u0.total_V(), 2.5, 1e-12);
  // e = 12 um: de/dt = 2 um / 0.4 ms = 5000 um/s -> 0.15*12 + 0.00024*5000 = 3.0 V
  auto u1 = c.update(12e-6, 0.0, 0.0);
  EXPECT_NEAR(u1.feedback_V, 3.0, 1e-9);
  c.reset();
  EXPECT_NEAR(c.update(12e-6, 0.0, 0.0).feedback_V, 1.8, 1e-12);
}
