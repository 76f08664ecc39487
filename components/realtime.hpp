// Real-time practice for the servo nodes: lock memory and run under SCHED_FIFO when
// the system permits, so page faults and ordinary processes do not delay the loop.
#pragma once

#include <string>

namespace iterum::realtime {

// Call before creating the DDS participant: its threads inherit the policy. Returns a
// one-line description of what was (or could not be) done, for the node's log.
std::string prepare_process(int fifo_priority);

}  // namespace iterum::realtime
