#include "supervisor/learn_series.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "supervisor/experiment.hpp"
#include "supervisor/journal.hpp"
#include "supervisor/recorded_trial.hpp"

namespace iterum::supervisor {
namespace fs = std::filesystem;

namespace {

// The new trial's guard events and the law's result lines, for the report; the replayed
// trials' were reported by the calls that recorded them.
class SeriesObserver final : public ExperimentObserver {
 public:
  explicit SeriesObserver(std::vector<std::string>& notes) : notes_(notes) {}
  void guard_event(const GuardEvent&, const std::string& text) override { result(text); }
  void result(const std::string& text) override {
    if (live) notes_.push_back(text);
  }
  bool live = false;

 private:
  std::vector<std::string>& notes_;
};

// One call at a time on a series: an exclusive lock on DIR/state/lock while it runs.
class SeriesLock {
 public:
  explicit SeriesLock(const std::string& state_dir) {
    const std::string path = state_dir + "/state/lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot open " + path);
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw LearnInputError(state_dir + ": another iterum learn is working on this series");
    }
  }
  ~SeriesLock() { ::close(fd_); }
  SeriesLock(const SeriesLock&) = delete;
  SeriesLock& operator=(const SeriesLock&) = delete;

 private:
  int fd_ = -1;
};

std::string digest_text(std::uint64_t d) { return std::to_string(d); }

// The series in dir fits the call: --init a new (or empty) directory, or one this config
// began without recording a trial yet; otherwise a series of this very config.
void check_state_dir(const config::ExperimentConfig& cfg, const LearnStep& step) {
  const std::string& dir = step.state_dir;
  std::optional<std::uint64_t> digest;
  try {
    digest = journal_digest(dir);
  } catch (const JournalError& e) {
    throw LearnInputError(std::string(e.what()) + ": " + dir + " is not an iterum learn series");
  }
  if (digest && *digest != cfg.digest) {
    throw LearnInputError(dir + ": the series was begun with another config (digest " + digest_text(*digest) +
                          ", this one's " + digest_text(cfg.digest) + "): learn with the config it began with (" + dir +
                          "/config.yaml is its copy), or --init a new directory");
  }
  std::error_code ec;
  if (step.init) {
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw LearnInputError(dir + ": exists and is not a directory");
    if (!digest && fs::exists(dir, ec) && !fs::is_empty(dir, ec)) {
      throw LearnInputError(dir + ": not empty, and no series: --init needs a new or empty directory");
    }
  } else if (!digest) {
    throw LearnInputError(dir + ": no series here (no " + dir + "/state/journal.txt): start one with --init");
  }
}

void check_reference(const config::ExperimentConfig& cfg, const Eigen::VectorXd& recorded,
                     std::vector<std::string>& notes) {
  const auto desired = roles::desired_trajectory(cfg);
  double worst = 0.0, range = 0.0, at_s = 0.0;
  for (Eigen::Index k = 0; k < recorded.size(); ++k) {
    const double x_d = desired[static_cast<std::size_t>(k)].position_m;
    range = std::max(range, std::abs(x_d));
    if (std::abs(recorded[k] - x_d) > worst) {
      worst = std::abs(recorded[k] - x_d);
      at_s = static_cast<double>(k) * cfg.sample_time_s;
    }
  }
  if (worst > 1e-6 * std::max(range, 1e-12)) {
    char b[300];
    std::snprintf(b, sizeof b, "note: the recorded reference differs from the config's trajectory by up to %.4g %s (at "
                  "t = %.6g s): the reference column is x_d alone, without the learned offset", worst * cfg.output.scale,
                  cfg.output.unit.c_str(), at_s);
    notes.push_back(b);
  }
}

// The record Experiment learns from: what the target measured, and what this series issued
// for the trial (the learned offset and feedforward; the target's own feedforward and the
// feedback part of its input are not known here and are not needed by any law).
roles::TrialData trial_record(const RecordedTrial& r, int trial, const roles::LearningUpdate& applied) {
  const Eigen::Index n = r.output_m.size();
  roles::TrialData d;
  d.trial = trial;
  d.applied_update_trial = applied.based_on_trial;
  d.reference_m = r.reference_m;
  d.position_m = r.output_m;
  d.control_V = r.input_V;
  d.reference_offset_m = applied.reference_offset_m.size() == n ? applied.reference_offset_m : Eigen::VectorXd::Zero(n);
  d.feedforward_V = applied.feedforward_V.size() == n ? applied.feedforward_V : Eigen::VectorXd::Zero(n);
  d.rbf_offset_m = Eigen::VectorXd::Zero(n);
  d.feedback_V = Eigen::VectorXd::Zero(n);
  return d;
}

std::string update_path(const LearnStep& step, int trial) {
  if (!step.out.empty()) return step.out;
  char name[32];
  std::snprintf(name, sizeof name, "/update_%03d.csv", trial);
  return step.state_dir + name;
}

}  // namespace

std::string learn_refusal(const config::ExperimentConfig& cfg) {
  const std::string supported =
      "; iterum learn supports the laws that learn between trials from the recorded error alone (every learning.law "
      "but none, rbf and rbf_ilc)";
  if (cfg.task == config::Task::kTunePid) {
    return "task tune_pid sets new feedback gains and replaces the reference between trials, which a recorded-trial "
           "series cannot hand to a target" + supported;
  }
  if (cfg.task == config::Task::kIdentifyRipple) return "task identify_ripple learns nothing between trials" + supported;
  if (cfg.learning.law == config::LearningLaw::kRbfIlc || cfg.learning.law == config::LearningLaw::kRbf) {
    return std::string("learning.law: ") + (cfg.learning.law == config::LearningLaw::kRbf ? "rbf" : "rbf_ilc") +
           " needs the controller's online RBF network (3.6), which adapts inside the servo loop" + supported;
  }
  if (cfg.learning.law == config::LearningLaw::kNone) return "learning.law: none learns nothing between trials" + supported;
  return "";
}

LearnReport learn_step(const config::ExperimentConfig& cfg, const LearnStep& step) {
  if (const std::string why = learn_refusal(cfg); !why.empty()) throw LearnInputError(cfg.source_file + ": " + why);
  if (step.init == !step.recorded_trial.empty()) throw LearnInputError("give --init or --trial FILE (one of them)");
  check_state_dir(cfg, step);
  if (std::error_code ec; !step.out.empty() && !fs::is_directory(fs::absolute(step.out).parent_path(), ec)) {
    throw LearnInputError("--out " + step.out + ": no such directory");
  }
  LearnReport report;
  // The recorded trial is read before anything is opened for writing.
  std::optional<RecordedTrial> recorded;
  if (!step.init) {
    try {
      recorded = read_recorded_trial(step.recorded_trial, cfg);
    } catch (const RecordedTrialError& e) {
      throw LearnInputError(e.what());
    }
    if (!recorded->ignored_columns.empty()) {
      std::string names;
      for (const auto& c : recorded->ignored_columns) names += (names.empty() ? "" : ", ") + c;
      report.notes.push_back("note: ignored column" + std::string(recorded->ignored_columns.size() > 1 ? "s " : " ") + names);
    }
    check_reference(cfg, recorded->reference_m, report.notes);
  }
  std::error_code ec;
  fs::create_directories(step.state_dir + "/state", ec);  // --init's; a series has it
  if (ec) throw std::runtime_error("cannot create " + step.state_dir + "/state: " + ec.message());
  SeriesLock lock(step.state_dir);
  SupervisorJournal journal(step.state_dir, cfg.digest, 0, 1);  // the run id means nothing offline
  SeriesObserver observer(report.notes);
  Experiment exp(cfg, "", &observer);
  JournalReplay replay;
  try {
    replay = replay_journal(exp, journal);
  } catch (const JournalError& e) {
    throw LearnInputError(step.state_dir + ": " + e.what());
  }
  const int trial = replay.last_recorded + 1;
  if (step.init && replay.last_recorded > 0) {
    throw LearnInputError(step.state_dir + ": already a series of this config, recorded up to trial " +
                          std::to_string(replay.last_recorded) + ": continue it without --init, or --init a new directory");
  }
  if (!step.init && replay.last_recorded >= cfg.trials) {
    throw LearnInputError(step.state_dir + ": the series is complete (all " + std::to_string(cfg.trials) +
                          " trials of experiment.trials recorded): --init a new directory to go on");
  }
  if (replay.learn_pending) {
    throw LearnInputError(step.state_dir + "/state/journal.txt: trial " + std::to_string(replay.last_recorded) +
                          " was recorded but not learned from (a call cut short): delete the lines after its last "
                          "'learn' line and call again with trial " + std::to_string(replay.last_recorded) + "'s file");
  }
  roles::LearningUpdate next = replay.latest;
  std::optional<roles::TrialData> d;
  if (step.init) {
    write_file_atomically(step.state_dir + "/config.yaml", cfg.as_run_yaml);
  } else {
    if (trial > 1 && journal.load(trial - 1).position_m == recorded->output_m) {
      report.notes.push_back("note: the recorded output is trial " + std::to_string(trial - 1) +
                             "'s, bit for bit: is this the new trial's export?");
    }
    d = trial_record(*recorded, trial, replay.latest);
    observer.live = true;
    report.recorded = trial;
    report.figures = exp.record(*d);
    report.first_e_rms = exp.trials().front().metrics.e_rms;
    if (trial < cfg.trials) {  // as a run: nothing is learned from the last trial
      std::string why;
      if (auto u = exp.learn(*d, trial + 1, &why)) {
        next = std::move(*u);
      } else {
        report.not_learned = why;
        next = exp.last_good_update(trial + 1);
      }
    }
    observer.live = false;
  }
  if (step.init || trial < cfg.trials) {
    report.next_trial = step.init ? 1 : trial + 1;
    std::string csv;
    try {
      csv = update_csv(cfg, next);
    } catch (const std::invalid_argument& e) {
      throw LearnInputError(cfg.source_file + ": " + e.what());
    }
    report.out_path = update_path(step, report.next_trial);
    write_file_atomically(report.out_path, csv);
    report.next_rollout = exp.law()->rollout(report.next_trial);  // learn_refusal: there is a law
  } else {
    report.next_trial = 0;
  }
  if (d) {
    if (trial < cfg.trials) {
      journal.record_and_learned(*d, exp.law_state());
    } else {
      journal.record(*d);
    }
  }
  return report;
}

}  // namespace iterum::supervisor
