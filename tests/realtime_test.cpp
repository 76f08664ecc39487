// Real-time setup of the servo nodes. Each case runs in a child process: the scheduling
// policy, CPU affinity and memory locking it sets must not leak into the test runner.
#include "components/realtime.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

namespace rt = iterum::realtime;

namespace {
constexpr int kNotPermitted = 77;

int in_child(const std::function<int()>& body) {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(body());
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

struct ThreadSched {
  int policy = -1, priority = -1;
  cpu_set_t cpus;
};
ThreadSched this_thread_sched() {
  ThreadSched t;
  sched_param sp{};
  ::pthread_getschedparam(::pthread_self(), &t.policy, &sp);
  t.priority = sp.sched_priority;
  CPU_ZERO(&t.cpus);
  ::pthread_getaffinity_np(::pthread_self(), sizeof t.cpus, &t.cpus);
  return t;
}
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
}  // namespace

TEST(Realtime, DdsThreadsInheritFifoAndTheServoCpuAndTheRecordThreadLeavesBoth) {
  cpu_set_t all;
  CPU_ZERO(&all);
  ASSERT_EQ(::sched_getaffinity(0, sizeof all, &all), 0);
  if (CPU_COUNT(&all) < 2) GTEST_SKIP() << "needs two CPUs";
  int servo_cpu = 0;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &all)) servo_cpu = c;  // the last one, as a deployment would pick
  }
  const int rc = in_child([&] {
    const std::string d = rt::prepare_process(40, servo_cpu);
    if (!has(d, "SCHED_FIFO priority 40")) return kNotPermitted;
    if (!has(d, "servo path on CPU " + std::to_string(servo_cpu))) return 1;
    ThreadSched created;  // a thread created now, as the DDS participant's are
    std::thread([&] { created = this_thread_sched(); }).join();
    if (created.policy != SCHED_FIFO || created.priority != 40) return 2;
    if (CPU_COUNT(&created.cpus) != 1 || !CPU_ISSET(servo_cpu, &created.cpus)) return 3;
    const cpu_set_t process = rt::process_cpus();  // as it was before the pin
    if (!CPU_EQUAL(&all, &process)) return 4;

    if (!has(rt::leave_servo_path(40), "SCHED_FIFO priority 39")) return 5;
    const ThreadSched left = this_thread_sched();
    if (left.policy != SCHED_FIFO || left.priority != 39) return 6;
    if (!CPU_EQUAL(&left.cpus, &all)) return 7;  // back on every CPU of the process

    rt::CpuWakeGuard awake;  // a poller on every CPU of the process, pinned or not
    if (!has(awake.description(), std::to_string(CPU_COUNT(&all)) + " idle poller")) return 8;
    return 0;
  });
  if (rc == kNotPermitted) GTEST_SKIP() << "SCHED_FIFO is not permitted here";
  EXPECT_EQ(rc, 0);
}

TEST(Realtime, ACpuTheProcessMayNotUseIsAWarningAndNoPin) {
  const int rc = in_child([] {
    cpu_set_t before;
    CPU_ZERO(&before);
    ::sched_getaffinity(0, sizeof before, &before);
    const std::string d = rt::prepare_process(40, CPU_SETSIZE - 1);
    if (!has(d, "warning: cannot run on CPU " + std::to_string(CPU_SETSIZE - 1))) return 1;
    const ThreadSched now = this_thread_sched();
    return CPU_EQUAL(&now.cpus, &before) ? 0 : 2;
  });
  EXPECT_EQ(rc, 0);
}

TEST(Realtime, BelowPriorityOneTheRecordThreadFallsBackToSchedOther) {
  const int rc = in_child([] {
    if (!has(rt::prepare_process(1), "SCHED_FIFO priority 1")) return kNotPermitted;
    if (!has(rt::leave_servo_path(1), "SCHED_OTHER")) return 1;
    return this_thread_sched().policy == SCHED_OTHER ? 0 : 2;
  });
  if (rc == kNotPermitted) GTEST_SKIP() << "SCHED_FIFO is not permitted here";
  EXPECT_EQ(rc, 0);
}

TEST(Realtime, AScopedPriorityIsInheritedByThreadsMadeMeanwhileAndThenRestored) {
  const int rc = in_child([] {
    if (!has(rt::prepare_process(40), "SCHED_FIFO priority 40")) return kNotPermitted;
    ThreadSched made;  // as a servo reader's receive thread, made while the priority is raised
    {
      const rt::ScopedFifoPriority above(41);
      if (!above.raised()) return 1;
      std::thread([&] { made = this_thread_sched(); }).join();
    }
    if (made.policy != SCHED_FIFO || made.priority != 41) return 2;
    const ThreadSched after = this_thread_sched();
    return after.policy == SCHED_FIFO && after.priority == 40 ? 0 : 3;
  });
  if (rc == kNotPermitted) GTEST_SKIP() << "SCHED_FIFO is not permitted here";
  EXPECT_EQ(rc, 0);
}

// PeriodicClock: absolute deadlines, one period apart however late the thread wakes.
TEST(PeriodicClock, DeadlinesAreAbsoluteAndOnePeriodApart) {
  EXPECT_THROW(rt::PeriodicClock(0.0), std::invalid_argument);
  EXPECT_THROW(rt::PeriodicClock(-1e-3), std::invalid_argument);
  rt::PeriodicClock clock(2e-3);
  clock.start();
  EXPECT_LE(clock.seconds_to_deadline(), 0.0);  // the current tick: due already
  clock.advance();
  const double left = clock.seconds_to_deadline();
  EXPECT_GT(left, 0.0);
  EXPECT_LE(left, 2e-3);
  // The same instant on the system clock: now + what is left (to the clock reads' spread).
  timespec real{};
  ::clock_gettime(CLOCK_REALTIME, &real);
  const double real_now_ns = static_cast<double>(real.tv_sec) * 1e9 + static_cast<double>(real.tv_nsec);
  EXPECT_NEAR(static_cast<double>(clock.deadline_realtime_ns()) - real_now_ns, clock.seconds_to_deadline() * 1e9, 2e5);
  double left_s = -1.0;
  clock.deadline_realtime_ns(&left_s);  // what is left, from the same clock read
  EXPECT_NEAR(left_s, clock.seconds_to_deadline(), 2e-4);
  const double late = clock.sleep_until_deadline();
  EXPECT_GE(late, 0.0);
  EXPECT_LE(clock.seconds_to_deadline(), 0.0);
  // A thread that sleeps past several ticks finds the next deadline in the past, not
  // shifted by its lateness: the loop catches up instead of drifting.
  std::this_thread::sleep_for(std::chrono::milliseconds(7));
  clock.advance();
  EXPECT_LT(clock.seconds_to_deadline(), 0.0);
  EXPECT_GT(clock.sleep_until_deadline(), 4e-3);  // returns at once, that late
}

TEST(PeriodicClock, StartsAtAGivenSystemClockTime) {
  const auto real_ns = [] {
    timespec t{};
    ::clock_gettime(CLOCK_REALTIME, &t);
    return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000LL + t.tv_nsec;
  };
  iterum::realtime::PeriodicClock c(0.001);
  const std::int64_t at = real_ns() + 30'000'000;  // 30 ms ahead
  c.start_at_realtime_ns(at);
  EXPECT_GE(real_ns(), at);  // it slept until then
  EXPECT_LE(c.seconds_to_deadline(), 0.0);  // the current tick is that time
  // A time already past is now: no sleep (not 5 s late).
  EXPECT_LT(c.start_at_realtime_ns(real_ns() - 5'000'000'000LL), 1.0);
}
