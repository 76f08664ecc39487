#include "components/loop_stats.hpp"

#include <gtest/gtest.h>

#include <thread>

using iterum::components::LoopStats;

TEST(LoopStats, PeriodPercentilesAreExactAndReset) {
  LoopStats s(1000, 1000);
  for (int i = 1; i <= 100; ++i) s.record(i);  // 1..100 us
  const auto p = s.take_period();
  EXPECT_EQ(p.count, 100u);
  EXPECT_DOUBLE_EQ(p.p50_us, 50.0);  // rank floor(0.5 * 99) = 49 -> 50
  EXPECT_DOUBLE_EQ(p.p99_us, 99.0);
  EXPECT_DOUBLE_EQ(p.max_us, 100.0);
  EXPECT_EQ(s.take_period().count, 0u);  // a new period
}

TEST(LoopStats, RunHistogramToOneMicrosecondAndOverflow) {
  LoopStats s(100, 4);
  for (int i = 0; i < 98; ++i) s.record(10.2);
  s.record(50.0);
  s.record(5000.0);  // beyond the tracked range: counted in the last bin, max exact
  const auto r = s.run();
  EXPECT_EQ(r.count, 100u);
  EXPECT_DOUBLE_EQ(r.p50_us, 11.0);  // upper edge of the 10 us bin
  EXPECT_DOUBLE_EQ(r.p99_us, 51.0);
  EXPECT_DOUBLE_EQ(r.max_us, 5000.0);
  EXPECT_EQ(s.take_period().count, 4u);  // the period buffer is bounded, never grows
}

TEST(LoopStats, ARecordingAndAReportingThreadLoseNoSample) {
  LoopStats s(100, 100000);
  std::uint64_t reported = 0;
  std::thread servo([&] {
    for (int i = 0; i < 50000; ++i) s.record(i % 100);
  });
  for (int i = 0; i < 200; ++i) reported += s.take_period().count;
  servo.join();
  reported += s.take_period().count;
  EXPECT_EQ(reported, 50000u);  // every sample in exactly one period
  EXPECT_EQ(s.run().count, 50000u);
}
