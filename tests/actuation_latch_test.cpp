// ActuationLatch: the real-time plant's rule for which actuation counts in a step.
#include "components/actuation_latch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>

using iterum::components::ActuationLatch;

namespace {
constexpr std::uint64_t kRun = 77;
constexpr std::int64_t kDeadline = 1'000'000;  // ns, CLOCK_REALTIME
}  // namespace

TEST(ActuationLatch, TheAwaitedActuationReceivedByTheDeadlineCountsOnce) {
  ActuationLatch latch;
  latch.open(kRun, 2, 5, kDeadline);
  const auto before = ActuationLatch::Clock::now();
  latch.consider(kRun, 2, 5, 0.25, kDeadline);      // at the deadline exactly: in time
  latch.consider(kRun, 2, 5, 0.75, kDeadline - 1);  // a duplicate: the step is latched already
  const auto c = latch.close();
  EXPECT_TRUE(c.got);
  EXPECT_EQ(c.u[0], 0.25);
  EXPECT_GE(c.at, before);
  EXPECT_EQ(c.late, 1u);
  // The next close counts only what came since.
  EXPECT_EQ(latch.close().late, 0u);
}

TEST(ActuationLatch, LateForeignStaleOrInvalidActuationsAreCountedNotLatched) {
  ActuationLatch latch;
  latch.consider(kRun, 2, 5, 0.1, 0);  // before the step was opened
  latch.open(kRun, 2, 5, kDeadline);
  latch.consider(kRun, 2, 5, 0.1, kDeadline + 1);  // received after the deadline
  latch.consider(kRun + 1, 2, 5, 0.1, 0);          // another run's
  latch.consider(kRun, 1, 5, 0.1, 0);              // another trial's
  latch.consider(kRun, 2, 4, 0.1, 0);              // an earlier step's
  latch.consider(kRun, 2, 5, std::nan(""), 0);      // not a number
  const auto c = latch.close();
  EXPECT_FALSE(c.got);
  EXPECT_EQ(c.late, 6u);
  // Closed: what arrives after the deadline's look no longer counts for the step.
  latch.consider(kRun, 2, 5, 0.1, 0);
  EXPECT_FALSE(latch.close().got);
}

TEST(ActuationLatch, ReopeningForTheNextStepForgetsTheLastOne) {
  ActuationLatch latch;
  latch.open(kRun, 2, 5, kDeadline);
  latch.consider(kRun, 2, 5, 0.5, 0);
  ASSERT_TRUE(latch.close().got);
  latch.open(kRun, 2, 6, 2 * kDeadline);
  const auto c = latch.close();
  EXPECT_FALSE(c.got);  // step 6's answer never came
}

TEST(ActuationLatch, OffersFromTheCallbackAndTheClockThreadAtOnce) {
  ActuationLatch latch;
  latch.open(kRun, 1, 1, kDeadline);
  std::thread callback([&] {
    for (int i = 0; i < 1000; ++i) latch.consider(kRun, 1, 0, 0.0, 0);  // stale ones
    latch.consider(kRun, 1, 1, 3.0, 0);
  });
  for (int i = 0; i < 1000; ++i) latch.consider(kRun, 0, 1, 0.0, 0);  // the last look's stale ones
  callback.join();
  const auto c = latch.close();
  EXPECT_TRUE(c.got);
  EXPECT_EQ(c.u[0], 3.0);
  EXPECT_EQ(c.late, 2000u);
}

// Several axes: an actuation counts only whole, with a finite value for every axis.
TEST(ActuationLatch, SeveralAxesCountOnlyWhole) {
  ActuationLatch latch(2);
  latch.open(1, 1, 0, std::numeric_limits<std::int64_t>::max());
  const double one[1] = {1.0};
  latch.consider(1, 1, 0, one, 1, 0);  // one value for two axes
  const double bad[2] = {1.0, std::nan("")};
  latch.consider(1, 1, 0, bad, 2, 0);
  const double good[2] = {1.0, -2.0};
  latch.consider(1, 1, 0, good, 2, 0);
  const auto c = latch.close();
  EXPECT_TRUE(c.got);
  EXPECT_EQ(c.u[0], 1.0);
  EXPECT_EQ(c.u[1], -2.0);
  EXPECT_EQ(c.late, 2u);
}
