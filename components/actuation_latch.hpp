// The real-time plant's rule for its input, as a drive latches its DAC: per step one
// actuation counts, the awaited one (run, trial, step), finite, received by the step's
// deadline (DDS' reception timestamp, CLOCK_REALTIME ns: in time even when its callback or
// the clock thread ran late). The reader's callback offers what arrives (consider); the
// clock thread opens a step before it writes the step's measurement and closes it at the
// deadline. The lock is held for O(1), never while taking from a reader, so neither thread
// waits for Fast DDS' reader lock while holding it. transport_pingpong --paced uses it too.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <mutex>

namespace iterum::components {

class ActuationLatch {
 public:
  using Clock = std::chrono::steady_clock;
  struct Closed {
    bool got = false;      // the awaited actuation came in time
    double u = 0.0;        // its value, if so
    Clock::time_point at;  // when it was latched, if so
    std::uint64_t late = 0;  // offers since the last close that did not count (earlier steps, late, invalid)
  };

  void open(std::uint64_t run, std::uint32_t trial, std::uint32_t step, std::int64_t deadline_real_ns) {
    std::lock_guard<std::mutex> lock(m_);
    run_ = run;
    trial_ = trial;
    step_ = step;
    deadline_ns_ = deadline_real_ns;
    got_ = false;
    open_ = true;
  }
  void consider(std::uint64_t run, std::uint32_t trial, std::uint32_t step, double u, std::int64_t received_ns) {
    std::lock_guard<std::mutex> lock(m_);
    if (open_ && run == run_ && trial == trial_ && step == step_ && std::isfinite(u) && received_ns <= deadline_ns_) {
      got_ = true;
      open_ = false;
      u_ = u;
      at_ = Clock::now();
    } else {
      ++late_;
    }
  }
  Closed close() {
    std::lock_guard<std::mutex> lock(m_);
    open_ = false;
    Closed c{got_, u_, at_, late_};
    late_ = 0;
    return c;
  }

 private:
  std::mutex m_;
  bool open_ = false, got_ = false;
  std::uint64_t run_ = 0;
  std::uint32_t trial_ = 0, step_ = 0;
  std::int64_t deadline_ns_ = 0;
  double u_ = 0.0;
  Clock::time_point at_{};
  std::uint64_t late_ = 0;
};

}  // namespace iterum::components
