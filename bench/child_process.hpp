// The two-process benchmarks' other side: this program again, with other arguments, in a
// process of its own (transport_pingpong's pong, trial_record_bench's reader).
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace iterum::bench {

// Forks and execs /proc/self/exe with args (args[0]: the program's name); the child's pid,
// or -1 when fork failed.
inline pid_t spawn_self(std::vector<std::string> args) {
  std::fflush(stdout);
  const pid_t child = ::fork();
  if (child == 0) {
    std::vector<char*> cargs;
    for (auto& a : args) cargs.push_back(&a[0]);
    cargs.push_back(nullptr);
    ::execv("/proc/self/exe", cargs.data());
    std::perror("execv");
    ::_exit(127);
  }
  return child;
}

// Waits up to timeout_s for the child to exit, and kills it past that: its wait status, or
// nothing when it had to be killed.
inline std::optional<int> reap_within(pid_t child, double timeout_s) {
  int status = 0;
  for (const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
       std::chrono::steady_clock::now() < until;) {
    if (::waitpid(child, &status, WNOHANG) == child) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ::kill(child, SIGKILL);
  ::waitpid(child, &status, 0);
  return std::nullopt;
}

}  // namespace iterum::bench
