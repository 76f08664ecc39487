// Latency statistics of a servo loop without allocating in it: a fixed 1 µs histogram
// for the whole run and a bounded sample buffer for the current report period. record()
// (the servo thread) and take_period() (one reporting thread) may run on different threads:
// they share a lock held for O(1), a buffer swap.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <mutex>
#include <vector>

namespace iterum::components {

struct LatencySummary {
  double p50_us = 0.0, p99_us = 0.0, p999_us = 0.0, max_us = 0.0;
  std::uint64_t count = 0;
};

class LoopStats {
 public:
  // Whole-run percentiles are exact to 1 µs up to max_tracked_us (above: counted there).
  explicit LoopStats(int max_tracked_us = 20000, int period_capacity = 8192)
      : hist_(static_cast<std::size_t>(max_tracked_us) + 1, 0) {
    period_.reserve(static_cast<std::size_t>(period_capacity));
    scratch_.reserve(static_cast<std::size_t>(period_capacity));
  }

  void record(double us) {
    if (!(us >= 0.0)) us = 0.0;
    const auto bin = std::min(static_cast<std::size_t>(us), hist_.size() - 1);
    ++hist_[bin];
    ++count_;
    max_ = std::max(max_, us);
    std::lock_guard<std::mutex> lock(period_m_);
    period_max_ = std::max(period_max_, us);
    if (period_.size() < period_.capacity()) period_.push_back(us);  // never reallocates
  }

  // Percentiles of the samples since the last call; starts a new period. The sorting is
  // done outside the lock, on the swapped-out buffer.
  LatencySummary take_period() {
    LatencySummary s;
    {
      std::lock_guard<std::mutex> lock(period_m_);
      scratch_.clear();
      std::swap(period_, scratch_);  // both keep their capacity
      s.max_us = period_max_;
      period_max_ = 0.0;
    }
    s.count = scratch_.size();
    if (!scratch_.empty()) {
      s.p50_us = nth(0.5);
      s.p99_us = nth(0.99);
      s.p999_us = nth(0.999);
    }
    return s;
  }

  // Percentiles of the whole run (1 µs resolution: the upper edge of the bin); call when
  // record() no longer runs.
  LatencySummary run() const {
    LatencySummary s;
    s.count = count_;
    s.max_us = max_;
    if (count_ == 0) return s;
    const auto at = [&](double q) {
      const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1));
      std::uint64_t seen = 0;
      for (std::size_t b = 0; b < hist_.size(); ++b) {
        seen += hist_[b];
        if (seen > rank) return std::min(static_cast<double>(b + 1), max_);
      }
      return max_;
    };
    s.p50_us = at(0.5);
    s.p99_us = at(0.99);
    s.p999_us = at(0.999);
    return s;
  }

 private:
  double nth(double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(scratch_.size() - 1));
    std::nth_element(scratch_.begin(), scratch_.begin() + k, scratch_.end());
    return scratch_[static_cast<std::size_t>(k)];
  }

  std::vector<std::uint64_t> hist_;
  std::mutex period_m_;  // guards period_ and period_max_
  std::vector<double> period_, scratch_;
  std::uint64_t count_ = 0;
  double max_ = 0.0, period_max_ = 0.0;
};

}  // namespace iterum::components
