#include "components/plant_parts.hpp"

#include <gtest/gtest.h>

using iterum::components::is_plant_role;
using iterum::components::plant_axis_role;
using iterum::components::StepAssembly;
using Offer = StepAssembly::Offer;

TEST(PlantParts, RolesOfAxisNodes) {
  EXPECT_EQ(plant_axis_role("y2"), "plant-y2");
  EXPECT_TRUE(is_plant_role("plant"));
  EXPECT_TRUE(is_plant_role("plant-y1"));
  EXPECT_FALSE(is_plant_role("controller"));
  EXPECT_FALSE(is_plant_role("plantation"));
}

TEST(PlantParts, LayoutOfOneNodeAndOfPerAxisNodes) {
  const StepAssembly one(2, false, 4, 8, 1);
  ASSERT_EQ(one.parts(), 1u);
  EXPECT_EQ(one.part_of(0, 2), 0u);
  EXPECT_EQ(one.part_of(0, 1), 1u);  // not this run's layout
  const StepAssembly per(3, true, 4, 8, 1);
  ASSERT_EQ(per.parts(), 3u);
  EXPECT_EQ(per.part_of(2, 1), 2u);
  EXPECT_EQ(per.first_axis(1), 1u);
  EXPECT_EQ(per.axes_of(1), 1u);
  EXPECT_EQ(per.part_of(0, 3), 3u);
  EXPECT_EQ(per.part_of(3, 1), 3u);
}

TEST(PlantParts, AStepIsCompleteWhenEveryAxisArrived) {
  StepAssembly a(2, true, 4, 8, 1);
  const double y1[] = {0.5}, u1[] = {-1.0}, y0[] = {0.25}, u0[] = {2.0};
  EXPECT_EQ(a.offer(1, 1, 0, y1, u1, 1, 3, 0, 1'000'700), Offer::kQueued);  // axis 1 first
  EXPECT_FALSE(a.complete(1, 0));
  EXPECT_EQ(a.missing(1, 0), 0u);
  EXPECT_EQ(a.offer(0, 1, 0, y0, u0, 2, 5, 1, 1'000'000), Offer::kQueued);
  ASSERT_TRUE(a.complete(1, 0));
  double y[2] = {}, u[2] = {};
  const auto s = a.take(y, u);
  EXPECT_EQ(y[0], 0.25);
  EXPECT_EQ(y[1], 0.5);
  EXPECT_EQ(u[0], 2.0);
  EXPECT_EQ(u[1], -1.0);
  EXPECT_EQ(s.skew_ns, 700);  // 1'000'700 - 1'000'000
  EXPECT_EQ(s.held, 3u);       // 1 + 2: each node's own
  EXPECT_EQ(s.saturated, 5u);  // the larger: both simulate the whole drive
  EXPECT_EQ(s.end_stop, 1u);
  EXPECT_FALSE(a.complete(1, 1));
  EXPECT_EQ(a.missing(1, 1), 0u);
}

TEST(PlantParts, StaleDuplicateAndGapAreRefusedAndANodeMayRunAhead) {
  StepAssembly a(2, true, 2, 3, 1);
  const double v[] = {1.0};
  EXPECT_EQ(a.offer(0, 1, 1, v, v, 0, 0, 0, 0), Offer::kOutOfOrder);  // a gap: step 0 first
  EXPECT_EQ(a.offer(0, 0, 0, v, v, 0, 0, 0, 0), Offer::kOutOfOrder);  // another trial
  EXPECT_EQ(a.offer(0, 1, 0, v, v, 0, 0, 0, 0), Offer::kQueued);
  EXPECT_EQ(a.offer(0, 1, 0, v, v, 0, 0, 0, 0), Offer::kOutOfOrder);  // a duplicate
  // Axis 0's node runs on into the next trial (2 steps per trial); axis 1's is late.
  EXPECT_EQ(a.offer(0, 1, 1, v, v, 0, 0, 0, 0), Offer::kQueued);
  EXPECT_EQ(a.offer(0, 2, 0, v, v, 0, 0, 0, 0), Offer::kQueued);
  EXPECT_EQ(a.offer(0, 2, 1, v, v, 0, 0, 0, 0), Offer::kFull);  // 3 deep
  EXPECT_EQ(a.offer(7, 1, 0, v, v, 0, 0, 0, 0), Offer::kUnknownPart);
  EXPECT_FALSE(a.complete(1, 0));
  EXPECT_EQ(a.missing(1, 0), 1u);
  const double w[] = {2.0};
  EXPECT_EQ(a.offer(1, 1, 0, w, w, 0, 0, 0, 0), Offer::kQueued);
  double y[2], u[2];
  ASSERT_TRUE(a.complete(1, 0));
  a.take(y, u);
  EXPECT_EQ(y[1], 2.0);
  EXPECT_EQ(a.missing(1, 1), 1u);
  // A freed slot takes axis 0's next step again.
  EXPECT_EQ(a.offer(0, 2, 1, v, v, 0, 0, 0, 0), Offer::kQueued);
}

TEST(PlantParts, OneNodeOfAllAxesIsOnePart) {
  StepAssembly a(2, false, 3, 4, 2);  // resumed at trial 2
  const double y2[] = {1.0, 2.0}, u2[] = {3.0, 4.0};
  EXPECT_EQ(a.offer(0, 1, 0, y2, u2, 0, 0, 0, 0), Offer::kOutOfOrder);
  EXPECT_EQ(a.offer(0, 2, 0, y2, u2, 4, 0, 0, 5), Offer::kQueued);
  ASSERT_TRUE(a.complete(2, 0));
  double y[2], u[2];
  const auto s = a.take(y, u);
  EXPECT_EQ(y[1], 2.0);
  EXPECT_EQ(u[0], 3.0);
  EXPECT_EQ(s.skew_ns, 0);
  EXPECT_EQ(s.held, 4u);
}
