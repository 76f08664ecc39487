// A node must exit even when its DDS teardown hangs. Fast DDS 2.9 was seen to: after a peer
// died, a plant's DDS event thread spun for minutes at the servo priority in a writer's
// periodic heartbeat (StatefulWriter::add_gaps_for_holes_in_history_) while the main thread
// deleted that writer. Made right after a node's participant, so destroyed just before it:
// from then on the teardown gets timeout_s, past which the process exits at once with the
// outcome it had, its failure logged first. Only for a process whose last work is the
// node (`iterum node` returns the node's code from main).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <string>
#include <thread>
#include <utility>

#include "components/nodes.hpp"
#include "core/log.hpp"

namespace iterum::nodes {

class TeardownWatchdog {
 public:
  // failure(): the reason of the failure being thrown ("" if unknown), asked on unwinding.
  TeardownWatchdog(const std::atomic<bool>& stop, std::function<std::string()> failure, double timeout_s = 5.0)
      : stop_(stop),
        failure_(std::move(failure)),
        timeout_s_(timeout_s),
        exceptions_(std::uncaught_exceptions()) {}
  // The outcome known (a node whose body returned it): made once the body is done, just
  // before the teardown; exits with `code`, naming `why` when the code is not kExitOk.
  TeardownWatchdog(int code, std::string why, double timeout_s = 5.0)
      : stop_(unused_stop_), known_code_(code), known_why_(std::move(why)), timeout_s_(timeout_s),
        exceptions_(std::uncaught_exceptions()) {}
  ~TeardownWatchdog() {
    const bool failed = known_code_ >= 0 ? known_code_ != kExitOk : std::uncaught_exceptions() > exceptions_;
    const int code = known_code_ >= 0 ? known_code_ : !failed ? kExitOk : stop_.load() ? kExitInterrupted : kExitFailure;
    std::string why;
    if (failed) {
      why = known_code_ >= 0 ? known_why_ : failure_ ? failure_() : std::string();
      if (why.empty()) why = "failed";
    }
    try {
      // Detached: when the teardown finishes, the process ends as the node returns.
      std::thread([code, why = std::move(why), timeout_s = timeout_s_] {
        std::this_thread::sleep_for(std::chrono::duration<double>(timeout_s));
        log::error("{}{}its DDS participant did not shut down within {:.1f} s; exiting", why, why.empty() ? "" : "; ",
                   timeout_s);
        std::_Exit(code);
      }).detach();
    } catch (...) {
    }
  }
  TeardownWatchdog(const TeardownWatchdog&) = delete;
  TeardownWatchdog& operator=(const TeardownWatchdog&) = delete;

 private:
  std::atomic<bool> unused_stop_{false};
  const std::atomic<bool>& stop_;
  std::function<std::string()> failure_;
  int known_code_ = -1;  // -1: from the exception in flight
  std::string known_why_;
  double timeout_s_;
  int exceptions_;
};

}  // namespace iterum::nodes
