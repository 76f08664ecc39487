#include "components/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace iterum::realtime {

std::string prepare_process(int fifo_priority) {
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
  return out;
}

}  // namespace iterum::realtime
