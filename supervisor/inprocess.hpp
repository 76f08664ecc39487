// The whole experiment in one process, no DDS: the same role objects and the same
// Experiment as the distributed nodes, wired directly (lockstep by construction).
#pragma once

#include <atomic>
#include <string>

#include "core/config.hpp"
#include "core/roles.hpp"
#include "supervisor/experiment.hpp"
#include "supervisor/progress.hpp"

namespace iterum::supervisor {

// Runs every trial of cfg through exp; returns the number of trials completed (fewer
// when stop was set). `last` receives the last trial's record when given.
int run_trials(const config::ExperimentConfig& cfg, Experiment& exp, const std::atomic<bool>* stop = nullptr,
               roles::TrialData* last = nullptr, ProgressLine* progress = nullptr);  // progress: the running fraction (figures reach it through exp's observer)

// run_trials with results in out_dir, a progress line on stdout and the experiment's log
// in out_dir/logs/inprocess.log, warnings and errors also on stderr (verbose: the whole log
// on stderr instead, no file). Returns a process
// exit status (0 ok, 1 failure, 130 interrupted).
int run_inprocess(const config::ExperimentConfig& cfg, const std::string& out_dir, const std::atomic<bool>& stop,
                  bool verbose = false);

}  // namespace iterum::supervisor
