#include "components/realtime.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <stdexcept>

namespace iterum::realtime {

namespace {
std::once_flag cpus_saved;
cpu_set_t cpus_at_start;
void save_process_cpus() {
  std::call_once(cpus_saved, [] {
    CPU_ZERO(&cpus_at_start);
    if (::sched_getaffinity(0, sizeof cpus_at_start, &cpus_at_start) != 0) {
      for (int cpu = 0, n = static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN)); cpu < n && cpu < CPU_SETSIZE; ++cpu) {
        CPU_SET(cpu, &cpus_at_start);
      }
    }
  });
}
}  // namespace

cpu_set_t process_cpus() {
  save_process_cpus();
  return cpus_at_start;
}

std::string prepare_process(int fifo_priority, int servo_cpu) {
  save_process_cpus();
  std::string out;
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    out = "memory locked";
  } else {
    out = std::string("warning: mlockall failed (") + std::strerror(errno) + ")";
  }
  sched_param sp{};
  sp.sched_priority = fifo_priority;
  if (::sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
    out += ", SCHED_FIFO priority " + std::to_string(fifo_priority);
  } else {
    out += std::string(", warning: SCHED_FIFO not permitted (") + std::strerror(errno) + "), running SCHED_OTHER";
  }
  if (servo_cpu >= 0) {
    cpu_set_t one;
    CPU_ZERO(&one);
    if (servo_cpu < CPU_SETSIZE) CPU_SET(servo_cpu, &one);
    if (servo_cpu < CPU_SETSIZE && CPU_ISSET(servo_cpu, &cpus_at_start) && ::sched_setaffinity(0, sizeof one, &one) == 0) {
      out += ", servo path on CPU " + std::to_string(servo_cpu);
    } else {
      out += ", warning: cannot run on CPU " + std::to_string(servo_cpu) + " (not one of this process'), not pinned";
    }
  }
  return out;
}

ScopedFifoPriority::ScopedFifoPriority(int priority) {
  if (::pthread_getschedparam(::pthread_self(), &policy_, &param_) != 0) return;
  sched_param sp{};
  sp.sched_priority = priority;
  raised_ = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp) == 0;
}

ScopedFifoPriority::~ScopedFifoPriority() {
  if (raised_) ::pthread_setschedparam(::pthread_self(), policy_, &param_);
}

std::string leave_servo_path(int fifo_priority) {
  save_process_cpus();
  std::string out;
  sched_param sp{};
  sp.sched_priority = fifo_priority - 1;
  const int policy = sp.sched_priority >= 1 ? SCHED_FIFO : SCHED_OTHER;
  if (policy == SCHED_OTHER) sp.sched_priority = 0;
  const int err = ::pthread_setschedparam(::pthread_self(), policy, &sp);
  if (err == 0) {
    out = policy == SCHED_FIFO ? "SCHED_FIFO priority " + std::to_string(sp.sched_priority) : std::string("SCHED_OTHER");
  } else {
    out = std::string("warning: priority unchanged (") + std::strerror(err) + ")";
  }
  if (::pthread_setaffinity_np(::pthread_self(), sizeof cpus_at_start, &cpus_at_start) == 0) {
    out += ", on CPUs " + std::to_string(CPU_COUNT(&cpus_at_start)) + " of the process";
  }
  return out;
}

namespace {
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}
}  // namespace

CpuWakeGuard::CpuWakeGuard() {
  latency_fd_ = ::open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
  if (latency_fd_ >= 0) {
    const std::int32_t zero = 0;
    if (::write(latency_fd_, &zero, sizeof zero) != static_cast<ssize_t>(sizeof zero)) {
      ::close(latency_fd_);
      latency_fd_ = -1;
    }
  }
  what_ = latency_fd_ >= 0 ? "cpu_dma_latency 0" : std::string("cpu_dma_latency not set (") + std::strerror(errno) + ")";

  const cpu_set_t allowed = process_cpus();
  int started = 0;
  std::string failed;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (!CPU_ISSET(cpu, &allowed)) continue;
    pollers_.emplace_back([this, cpu] {
      // First of all below every other thread (the process may be SCHED_FIFO: its threads
      // inherit that), then on its own CPU.
      sched_param none{};
      ::pthread_setschedparam(::pthread_self(), SCHED_IDLE, &none);
      cpu_set_t one;
      CPU_ZERO(&one);
      CPU_SET(cpu, &one);
      ::pthread_setaffinity_np(::pthread_self(), sizeof one, &one);
      while (!stop_.load(std::memory_order_relaxed)) cpu_relax();
    });
    ++started;
  }
  what_ += ", " + std::to_string(started) + " idle poller" + (started == 1 ? "" : "s") + " (SCHED_IDLE)";
}

CpuWakeGuard::~CpuWakeGuard() {
  stop_.store(true);
  for (auto& t : pollers_) t.join();
  if (latency_fd_ >= 0) ::close(latency_fd_);
}

namespace {
double seconds_of(const timespec& t) { return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec); }
timespec now_on(clockid_t c) {
  timespec t{};
  ::clock_gettime(c, &t);
  return t;
}
}  // namespace

PeriodicClock::PeriodicClock(double period_s) : period_ns_(std::lround(period_s * 1e9)) {
  if (period_ns_ <= 0) throw std::invalid_argument("PeriodicClock: the period must be positive");
  start();
}

void PeriodicClock::start() { deadline_ = now_on(CLOCK_MONOTONIC); }

double PeriodicClock::start_at_realtime_ns(std::int64_t t_ns) {
  const timespec mono = now_on(CLOCK_MONOTONIC), real = now_on(CLOCK_REALTIME);
  const std::int64_t ahead_ns =
      std::max<std::int64_t>(0, t_ns - (static_cast<std::int64_t>(real.tv_sec) * 1'000'000'000LL + real.tv_nsec));
  const std::int64_t at_ns = static_cast<std::int64_t>(mono.tv_sec) * 1'000'000'000LL + mono.tv_nsec + ahead_ns;
  deadline_.tv_sec = static_cast<time_t>(at_ns / 1'000'000'000LL);
  deadline_.tv_nsec = static_cast<long>(at_ns % 1'000'000'000LL);
  return sleep_until_deadline();
}

void PeriodicClock::advance() {
  deadline_.tv_nsec += period_ns_;
  while (deadline_.tv_nsec >= 1'000'000'000L) {
    deadline_.tv_nsec -= 1'000'000'000L;
    ++deadline_.tv_sec;
  }
}

double PeriodicClock::sleep_until_deadline() const {
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline_, nullptr) == EINTR) {
  }
  return std::max(0.0, -seconds_to_deadline());
}

double PeriodicClock::seconds_to_deadline() const { return seconds_of(deadline_) - seconds_of(now_on(CLOCK_MONOTONIC)); }

std::int64_t PeriodicClock::deadline_realtime_ns(double* seconds_left) const {
  const timespec mono = now_on(CLOCK_MONOTONIC), real = now_on(CLOCK_REALTIME);
  const std::int64_t left_ns = (static_cast<std::int64_t>(deadline_.tv_sec) - mono.tv_sec) * 1'000'000'000LL +
                               (deadline_.tv_nsec - mono.tv_nsec);
  if (seconds_left) *seconds_left = 1e-9 * static_cast<double>(left_ns);
  return static_cast<std::int64_t>(real.tv_sec) * 1'000'000'000LL + real.tv_nsec + left_ns;
}

}  // namespace iterum::realtime
