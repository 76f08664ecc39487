// The real-time plant's rule for its input, as a drive latches its DAC: per step one
// actuation counts, the awaited one (run, trial, step), finite, received by the step's
// deadline (DDS' reception timestamp, CLOCK_REALTIME ns: in time even when its callback or
// the clock thread ran late). The reader's callback offers what arrives (consider); the
// clock thread opens a step before it writes the step's measurement and closes it at the
// deadline. The lock is held for O(1), never while taking from a reader, so neither thread
// waits for Fast DDS' reader lock while holding it. transport_pingpong --paced uses it too.
// One value per axis: an actuation counts only whole (every axis, every value finite).
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <mutex>

namespace iterum::components {

class ActuationLatch {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::size_t kMaxAxes = 16;  // the IDL's MAX_AXES
  using Values = std::array<double, kMaxAxes>;
  explicit ActuationLatch(std::size_t axes = 1) : axes_(axes < kMaxAxes ? axes : kMaxAxes) {}
  struct Closed {
    bool got = false;      // the awaited actuation came in time
    Values u{};            // its values (axes() of them), if so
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
  void consider(std::uint64_t run, std::uint32_t trial, std::uint32_t step, const double* u, std::size_t count,
                std::int64_t received_ns) {
    bool finite = count == axes_;
    for (std::size_t a = 0; finite && a < count; ++a) finite = std::isfinite(u[a]);
    std::lock_guard<std::mutex> lock(m_);
    if (open_ && run == run_ && trial == trial_ && step == step_ && finite && received_ns <= deadline_ns_) {
      got_ = true;
      open_ = false;
      for (std::size_t a = 0; a < count; ++a) u_[a] = u[a];
      at_ = Clock::now();
    } else {
      ++late_;
    }
  }
  void consider(std::uint64_t run, std::uint32_t trial, std::uint32_t step, double u, std::int64_t received_ns) {
    consider(run, trial, step, &u, 1, received_ns);
  }
  std::size_t axes() const { return axes_; }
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
  std::size_t axes_;
  Values u_{};
  Clock::time_point at_{};
  std::uint64_t late_ = 0;
};

}  // namespace iterum::components
