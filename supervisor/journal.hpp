// The supervisor's journal: every trial record it learned from, persisted after each
// trial, so a restarted supervisor replays them through the same Experiment and resumes
// with exactly the learning state it had (lockstep: bit-identical results).
//
// Why records, not a snapshot of each learner's state: one format for every learning law
// (P-type, RC's two periods, predictive ILC's observer, the tuner's phases), and replay is
// the very code path of the uninterrupted run, so resuming cannot drift from it. Why a
// file, not Fast DDS PERSISTENT durability: the journal must be in step with the results
// directory it explains (same disk, same atomic renames), and readable without DDS.
//
// Layout: <results>/state/journal.txt, one event per line ("run ID DIGEST", then
// "record N" / "learn N" in the order they happened), appended and fsynced; each record in
// <results>/state/trial_NNN.bin, written whole (temporary file, rename) before its line.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/roles.hpp"
#include "supervisor/experiment.hpp"

namespace iterum::supervisor {

class JournalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JournalEvent {
  enum class Kind { kRecord, kLearn } kind;
  int trial = 0;
};

class SupervisorJournal {
 public:
  // Opens (or creates) the journal of results_dir. An existing journal must be of the same
  // experiment (digest); its run id is adopted unless run_id is given and differs (error).
  // A new journal takes run_id, or fresh_run_id when run_id is 0.
  SupervisorJournal(const std::string& results_dir, std::uint64_t digest, std::uint64_t run_id,
                    std::uint64_t fresh_run_id);

  bool resumed() const { return !events_.empty(); }
  std::uint64_t run_id() const { return run_id_; }
  const std::vector<JournalEvent>& events() const { return events_; }  // of the earlier run(s)

  void record(const roles::TrialData& d);  // persists d, then its event
  // The learning law's state after learning from `trial` (LearningLaw::save_state), then
  // the event. Not to restore from (replay is the uninterrupted run's own path) but to
  // check it: a replay that does not reach the same state refuses to resume.
  void learned(int trial, const std::vector<double>& law_state = {});
  // record(d) then learned(d.trial, law_state), with both events in one fsynced append
  // (iterum learn: a call that dies leaves neither, or a record without its learn event).
  void record_and_learned(const roles::TrialData& d, const std::vector<double>& law_state);
  // The state saved with trial's learn event; nullopt when none was saved.
  std::optional<std::vector<double>> law_state(int trial) const;
  // True when no state was saved with trial's learn event, or `state` is it bit for bit.
  bool state_matches(int trial, const std::vector<double>& state) const;
  roles::TrialData load(int trial) const;

 private:
  void append(const std::string& line);
  std::string dir_;
  std::uint64_t run_id_ = 0;
  std::vector<JournalEvent> events_;
};

// The digest on the first line of results_dir's supervisor journal; nullopt when there is
// no journal there. Throws JournalError when the file is not a journal.
std::optional<std::uint64_t> journal_digest(const std::string& results_dir);

// Where a replayed journal left the run.
struct JournalReplay {
  roles::LearningUpdate latest;             // the initial update, or the last one learned
  std::map<int, roles::TrialData> records;  // by trial, those not yet learned from
  int last_recorded = 0;
  bool learn_pending = false;  // the journal ends with a record not learned from (last_recorded)
};

// The journal's records through exp (a fresh Experiment of the journal's config), in the
// order they happened: the very calls of the uninterrupted run, so exp ends in the state it
// had. Throws JournalError when the replay does not reach the law state saved with a learn
// event (a different build, a damaged record).
JournalReplay replay_journal(Experiment& exp, const SupervisorJournal& journal);

// The controller's journal: for each trial it completed, the learning update it applied and
// the measurements it answered. A restarted controller replays them through a fresh
// ControllerRole and so holds exactly the cross-trial state it had (the online RBF weights
// of (3.6), RLS' θ̂ and P of chapter 2, the gains of chapter 4), as the supervisor's journal
// does for learning. Files <dir>/controller_NNN.bin, written whole (temporary file,
// rename) before the trial's record is published, tagged with the run id.
class ControllerJournal {
 public:
  ControllerJournal(const std::string& dir, std::uint64_t run_id);
  void completed(int trial, const roles::LearningUpdate& applied, const Eigen::VectorXd& position_m);
  bool has(int trial) const;
  // Throws JournalError (missing, damaged, or of another run).
  void load(int trial, roles::LearningUpdate& applied, Eigen::VectorXd& position_m) const;
  const std::string& dir() const { return dir_; }

 private:
  std::string path(int trial) const;
  std::string dir_;
  std::uint64_t run_id_;
};

// The binary form of a trial record (tests).
std::string serialize(const roles::TrialData& d);
roles::TrialData deserialize(const std::string& bytes);  // throws JournalError

}  // namespace iterum::supervisor
