// TeardownWatchdog: a node whose DDS teardown hangs still exits, with its outcome. Each
// case runs in a child process (the watchdog ends the process it runs in).
#include "components/teardown_watchdog.hpp"
#include "core/log.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>

namespace nodes = iterum::nodes;

namespace {

// What the participant's destructor does when Fast DDS hangs in it.
struct HangingTeardown {
  ~HangingTeardown() {
    for (;;) ::pause();
  }
};

struct ChildResult {
  int code = -1;
  std::string err;
  double seconds = 0.0;
};

// Runs body in a child whose stderr is captured; waits for it to exit.
ChildResult in_child(const std::function<void()>& body) {
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ::dup2(fds[1], 2);
    iterum::log::init("plant");  // the role in its log lines
    ::alarm(10);  // without a working watchdog the child would hang: SIGALRM fails the case
    body();
    ::_exit(99);  // the body returned: its teardown did not hang
  }
  ::close(fds[1]);
  ChildResult r;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) r.err.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
  return r;
}

}  // namespace

TEST(TeardownWatchdog, AFailingNodeWhoseTeardownHangsExitsWithItsFailureNamed) {
  const auto r = in_child([] {
    std::atomic<bool> stop{false};
    try {
      HangingTeardown participant;
      const nodes::TeardownWatchdog watchdog(stop, [] { return std::string("no actuation for 1 s"); }, 0.2);
      throw std::runtime_error("no actuation for 1 s");
    } catch (...) {
    }
  });
  EXPECT_EQ(r.code, nodes::kExitFailure);
  EXPECT_NE(r.err.find("[plant@"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("] error: no actuation for 1 s; its DDS participant did not shut down within 0.2 s"),
            std::string::npos)
      << r.err;
  EXPECT_GE(r.seconds, 0.2);
  EXPECT_LT(r.seconds, 5.0);
}

TEST(TeardownWatchdog, ASucceededOrInterruptedNodeKeepsItsExitStatus) {
  const auto ok = in_child([] {
    std::atomic<bool> stop{false};
    HangingTeardown participant;
    const nodes::TeardownWatchdog watchdog(stop, [] { return std::string(); }, 0.1);
  });
  EXPECT_EQ(ok.code, nodes::kExitOk);
  EXPECT_NE(ok.err.find("] error: its DDS participant did not shut down"), std::string::npos) << ok.err;

  const auto interrupted = in_child([] {
    std::atomic<bool> stop{true};
    try {
      HangingTeardown participant;
      const nodes::TeardownWatchdog watchdog(stop, [] { return std::string(); }, 0.1);
      throw 1;  // as Interrupted is thrown
    } catch (...) {
    }
  });
  EXPECT_EQ(interrupted.code, nodes::kExitInterrupted);
  EXPECT_NE(interrupted.err.find("] error: failed; its DDS participant"), std::string::npos) << interrupted.err;
}

TEST(TeardownWatchdog, ATeardownThatFinishesIsLeftAlone) {
  const auto r = in_child([] {
    std::atomic<bool> stop{false};
    try {
      const nodes::TeardownWatchdog watchdog(stop, [] { return std::string("x"); }, 5.0);
      throw std::runtime_error("x");
    } catch (...) {
    }
  });
  EXPECT_EQ(r.code, 99);  // the body's own end, not the watchdog's
  EXPECT_EQ(r.err, "");
}
