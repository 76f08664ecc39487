// Real-time practice for the servo nodes: lock memory and run under SCHED_FIFO when
// the system permits, so page faults and ordinary processes do not delay the loop; keep
// the CPUs from idling while the loop runs, so a wake-up is not delayed by the CPU's own.
#pragma once

#include <sched.h>
#include <time.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

namespace iterum::realtime {

// Call before creating the DDS participant: its threads inherit the policy and, with
// servo_cpu >= 0, the CPU (the servo path then stays on one CPU: no cross-CPU wake-ups).
// Returns a one-line description of what was (or could not be) done, for the node's log.
std::string prepare_process(int fifo_priority, int servo_cpu = -1);

// For a thread of a servo node that is not on the servo path (the controller's own, which
// journals and publishes a trial's record while the next trial runs): one priority below
// the servo threads (SCHED_OTHER below priority 1), on every CPU the process started with,
// so its work never holds up a step. Returns a description, for the node's log.
std::string leave_servo_path(int fifo_priority);

// While it lives, the calling thread runs at SCHED_FIFO `priority` (threads it creates then
// inherit that); then its policy is restored. Without permission it changes nothing.
class ScopedFifoPriority {
 public:
  explicit ScopedFifoPriority(int priority);
  ~ScopedFifoPriority();
  ScopedFifoPriority(const ScopedFifoPriority&) = delete;
  ScopedFifoPriority& operator=(const ScopedFifoPriority&) = delete;
  bool raised() const { return raised_; }

 private:
  int policy_ = SCHED_OTHER;
  sched_param param_{};
  bool raised_ = false;
};

// The CPUs the process could use before prepare_process pinned it (its own, if never).
cpu_set_t process_cpus();

// While it lives, no CPU enters an idle state: it asks the kernel for zero wake-up latency
// (/dev/cpu_dma_latency, as cyclictest does; honoured where a cpuidle driver is loaded) and
// runs one SCHED_IDLE thread per CPU of process_cpus() that only spins. SCHED_IDLE yields to every other
// thread at once, so it takes no time from any of them; what it buys is that the CPU is
// running when the servo thread's timer or a sample's interrupt arrives, instead of halted
// (a halted virtual CPU waited for its host to schedule it: up to milliseconds here).
class CpuWakeGuard {
 public:
  CpuWakeGuard();
  ~CpuWakeGuard();
  CpuWakeGuard(const CpuWakeGuard&) = delete;
  CpuWakeGuard& operator=(const CpuWakeGuard&) = delete;
  // What was done, for the node's log.
  const std::string& description() const { return what_; }

 private:
  int latency_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> pollers_;
  std::string what_;
};

// The deadlines of a periodic loop: absolute CLOCK_MONOTONIC ticks (clock_nanosleep with
// TIMER_ABSTIME), so a late wake-up never shifts the ones after it.
class PeriodicClock {
 public:
  explicit PeriodicClock(double period_s);
  void start();    // the current tick is now
  // The current tick is the system-clock time t_ns (ns since 1970), and the caller sleeps
  // until then: nodes on one host (or on hosts whose clocks are synchronised, PTP) given one
  // t_ns tick on one grid. A t_ns already past is now. Returns how late it woke (s, >= 0).
  double start_at_realtime_ns(std::int64_t t_ns);
  void advance();  // the deadline moves on one period
  // Until the deadline; returns how late the thread woke (s, >= 0).
  double sleep_until_deadline() const;
  double seconds_to_deadline() const;
  // The deadline on CLOCK_REALTIME, in ns: DDS stamps a sample's reception with that clock.
  // With seconds_left, also seconds_to_deadline(), from the same clock read.
  std::int64_t deadline_realtime_ns(double* seconds_left = nullptr) const;

 private:
  long period_ns_;
  timespec deadline_{};
};

}  // namespace iterum::realtime
