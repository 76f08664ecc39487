// iterum learn: learning from trials run on a target that cannot speak DDS (dSPACE,
// Simulink Real-Time, a PLC). The user runs trial i on the target, exports it
// (recorded_trial.hpp), calls iterum learn, and loads trial i+1's signals; the law's state
// stays in a state directory between calls.
//
// The state directory is the supervisor's own journal (journal.hpp, in DIR/state): each call
// replays the series' records through a fresh Experiment, exactly as a restarted supervisor
// does, then records and learns from the new trial through the same Experiment::record and
// Experiment::learn (the same LearningLaw, learning guard and limit checks as iterum run).
// So a series gives the figures of a run of the same config, bit for bit when the files
// carry the plant's own unit (tested). A call that fails changes nothing: every check comes
// first, the update file is written (temporary file, rename) before the journal learns of
// the trial, and the journal's two events of a call go in one append.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "supervisor/results.hpp"

namespace iterum::supervisor {

// Bad usage, a bad recorded trial, or a state directory that does not fit the call: the
// message says which and what to do. Nothing was written.
class LearnInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LearnStep {
  std::string state_dir;
  bool init = false;           // start the series: write trial 1's update
  std::string recorded_trial;  // otherwise: the CSV of the trial the target just ran
  std::string out;             // the update file; "": <state_dir>/update_NNN.csv (NNN: its trial)
};

struct LearnReport {
  int recorded = 0;          // the trial learned from (0 for --init)
  TrialSummary figures;      // its e_MAX and e_RMS (the config's output unit)
  double first_e_rms = 0.0;  // trial 1's
  int next_trial = 1;        // the trial the update is for; 0: the series is complete
  std::string next_rollout;  // its role for a law with probe rollouts ("" otherwise)
  std::string out_path;      // the update written ("" when the series is complete)
  std::string not_learned;   // why the last good update was issued again ("" : learned)
  std::vector<std::string> notes;  // guard events, the law's results, ignored columns
};

// Why iterum learn cannot run cfg's learning ("" : it can): no law between trials, or a law
// that needs the controller's online parts or changes its gains.
std::string learn_refusal(const config::ExperimentConfig& cfg);

// One call. Throws LearnInputError (nothing written), or std::runtime_error when a file
// cannot be written.
LearnReport learn_step(const config::ExperimentConfig& cfg, const LearnStep& step);

}  // namespace iterum::supervisor
