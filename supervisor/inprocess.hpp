// The whole experiment in one process, no DDS: the same role objects and the same
// Experiment as the distributed nodes, wired directly (lockstep by construction).
#pragma once

#include <atomic>
#include <string>

#include "components/config.hpp"

namespace iterum::supervisor {

// Returns a process exit status (0 ok, 1 failure, 130 interrupted).
int run_inprocess(const config::ExperimentConfig& cfg, const std::string& out_dir, const std::atomic<bool>& stop);

}  // namespace iterum::supervisor
