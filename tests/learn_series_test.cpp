#include "supervisor/learn_series.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>

#include "recorded_target.hpp"
#include "supervisor/experiment.hpp"
#include "supervisor/inprocess.hpp"
#include "test_util.hpp"

using namespace iterum;
namespace fs = std::filesystem;

namespace {

struct Series {
  std::string root = test::scratch_dir("learn_series");
  std::string state = root + "/state";
  Series() {
    fs::remove_all(root);
    fs::create_directories(root);
  }
  ~Series() { fs::remove_all(root); }
  supervisor::LearnReport init(const config::ExperimentConfig& cfg) const {
    supervisor::LearnStep s;
    s.state_dir = state;
    s.init = true;
    return supervisor::learn_step(cfg, s);
  }
  supervisor::LearnReport learn(const config::ExperimentConfig& cfg, const std::string& recorded) const {
    supervisor::LearnStep s;
    s.state_dir = state;
    s.recorded_trial = recorded;
    return supervisor::learn_step(cfg, s);
  }
};

// Every file under dir with its contents: what a failed call must leave as it was.
std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[e.path().string()] = test::read_text(e.path().string());
  }
  return files;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const supervisor::LearnInputError& e) {
    return e.what();
  }
  return "(no LearnInputError)";
}

// The config's run in process, and the same trials run one by one on a simulated target
// with iterum learn between them: each trial's figures, and the last trial's output, must
// be the run's bit for bit. Returns the series' reports.
std::vector<supervisor::LearnReport> expect_series_matches_run(const config::ExperimentConfig& cfg,
                                                               bool learns = true) {
  supervisor::Experiment run(cfg, "", nullptr);
  roles::TrialData run_last;
  EXPECT_EQ(supervisor::run_trials(cfg, run, nullptr, &run_last), cfg.trials);

  Series s;
  test::RecordedTarget target(cfg);
  std::vector<supervisor::LearnReport> reports{s.init(cfg)};
  EXPECT_EQ(reports[0].next_trial, 1);
  for (int trial = 1; trial <= cfg.trials; ++trial) {
    const std::string update = reports.back().out_path;
    EXPECT_EQ(update, s.state + "/update_" + (trial < 10 ? "00" : "0") + std::to_string(trial) + ".csv");
    target.run(trial, update);
    reports.push_back(s.learn(cfg, target.export_trial(s.root + "/recorded.csv")));
    const auto& r = reports.back();
    EXPECT_EQ(r.recorded, trial);
    EXPECT_EQ(r.figures.metrics.e_max, run.trials()[trial - 1].metrics.e_max) << "trial " << trial;
    EXPECT_EQ(r.figures.metrics.e_rms, run.trials()[trial - 1].metrics.e_rms) << "trial " << trial;
    EXPECT_EQ(r.figures.rollout, run.trials()[trial - 1].rollout);
    EXPECT_EQ(r.next_trial, trial < cfg.trials ? trial + 1 : 0);
  }
  const auto rec = supervisor::read_recorded_trial(s.root + "/recorded.csv", cfg);
  EXPECT_EQ(rec.output_m, run_last.position_m);
  EXPECT_TRUE(reports.back().out_path.empty());  // nothing learned from the last trial, as in a run
  // A trial past the series' end is refused.
  EXPECT_NE(message_of([&] { s.learn(cfg, s.root + "/recorded.csv"); }).find("the series is complete (all"),
            std::string::npos);
  // The run learned something: the comparison is not of ten equal trials.
  if (learns) EXPECT_LT(run.trials().back().metrics.e_rms, 0.9 * run.trials().front().metrics.e_rms);
  return reports;
}

}  // namespace

// Chapter 6's P-type ILC on the input (feedforward_V), an LTI plant in its own unit.
TEST(LearnSeries, TenCallsGiveTheFiguresOfATenTrialRunFeedforward) {
  expect_series_matches_run(test::shipped_config("ch6_pure_ilc_none.yaml", {"experiment.trials=10"}));
}

// Chapter 5's repetitive control: the plant's state carries over from period to period and
// the law keeps the previous period (its saved state) between calls.
TEST(LearnSeries, TenCallsGiveTheFiguresOfATenTrialRunRepetitiveControl) {
  expect_series_matches_run(test::shipped_config("ch5_rc_delay.yaml", {"experiment.trials=10"}));
}

// The model-free ILC's probes are trials of the series: each call says the next one's role.
TEST(LearnSeries, TenCallsGiveTheFiguresOfATenTrialRunModelFreeProbes) {
  const auto cfg = test::shipped_config("flex_model_free_ilc.yaml", {"experiment.trials=10", "experiment.output_unit=m"});
  const auto reports = expect_series_matches_run(cfg);
  EXPECT_EQ(reports[0].next_rollout, "learn");
  EXPECT_EQ(reports[1].next_rollout, "probe_mean");
  EXPECT_EQ(reports[2].next_rollout, "probe_perturbed");
  EXPECT_EQ(reports[3].next_rollout, "learn");
}

// The learning guard of a run judges a series' updates too: one beyond the plant's input
// limit is not issued, the last good one is, and the call says why.
TEST(LearnSeries, TheLearningGuardKeepsAnUpdateBeyondTheLimitsFromTheTarget) {
  const auto cfg = test::shipped_config("ch6_pure_ilc_none.yaml", {"experiment.trials=3", "plant.limits.input_max=0.3"});
  const auto reports = expect_series_matches_run(cfg, false);
  ASSERT_EQ(reports.size(), 4u);
  EXPECT_NE(reports[1].not_learned.find("learning guard: the input would reach"), std::string::npos);
  ASSERT_EQ(reports[1].notes.size(), 1u);
  EXPECT_NE(reports[1].notes[0].find("learning guard: trial 1's update not applied"), std::string::npos);
  // Trial 2 runs the last good update, trial 1's (none): the target sees zeros.
  EXPECT_EQ(test::read_text(reports[1].out_path), test::read_text(reports[0].out_path));
}

TEST(LearnSeries, AFailedCallChangesNothing) {
  const auto cfg = test::shipped_config("ch6_pure_ilc_none.yaml", {"experiment.trials=4", "trajectory.duration_s=0.2"});
  Series s;
  test::RecordedTarget target(cfg);
  target.run(1, s.init(cfg).out_path);
  const auto first = s.learn(cfg, target.export_trial(s.root + "/t1.csv"));
  const auto before = snapshot(s.state);
  // A bad file: a sample short, a non-number. Nothing written, the next good call continues.
  std::string text = test::read_text(s.root + "/t1.csv");
  test::write_text(s.root + "/short.csv", text.substr(0, text.rfind('\n', text.size() - 2) + 1));
  EXPECT_NE(message_of([&] { s.learn(cfg, s.root + "/short.csv"); }).find("short.csv:41: 40 samples"), std::string::npos);
  text.replace(text.find('\n') + 1, text.find(',', text.find('\n')) - text.find('\n') - 1, "x");  // line 2's time
  test::write_text(s.root + "/bad.csv", text);
  EXPECT_NE(message_of([&] { s.learn(cfg, s.root + "/bad.csv"); }).find("bad.csv:2: time_s: 'x' is not a finite number"),
            std::string::npos);
  // Another config (a different gain) is refused, before anything is read or written.
  const auto other = test::shipped_config("ch6_pure_ilc_none.yaml",
                                          {"experiment.trials=4", "trajectory.duration_s=0.2", "learning.gain=0.4"});
  EXPECT_NE(message_of([&] { s.learn(other, s.root + "/t1.csv"); }).find("the series was begun with another config"),
            std::string::npos);
  EXPECT_NE(message_of([&] { s.init(other); }).find("the series was begun with another config"), std::string::npos);
  EXPECT_EQ(snapshot(s.state), before);
  // The series goes on from where the good calls left it.
  target.run(2, first.out_path);
  const auto second = s.learn(cfg, target.export_trial(s.root + "/t2.csv"));
  EXPECT_EQ(second.recorded, 2);
  EXPECT_TRUE(second.notes.empty());
  // The same export again is learned from (it is a trial), with a word about it.
  const auto again = s.learn(cfg, s.root + "/t2.csv");
  ASSERT_EQ(again.notes.size(), 1u);
  EXPECT_EQ(again.notes[0], "note: the recorded output is trial 2's, bit for bit: is this the new trial's export?");
}

TEST(LearnSeries, InitStartsASeriesOnlyWhereThereIsNoneOrAnEmptyOne) {
  const auto cfg = test::shipped_config("ch6_pure_ilc_none.yaml", {"experiment.trials=4", "trajectory.duration_s=0.2"});
  Series s;
  EXPECT_NE(message_of([&] { s.learn(cfg, s.root + "/t.csv"); }).find("no series here"), std::string::npos);
  fs::create_directories(s.state);
  test::write_text(s.state + "/notes.txt", "mine");
  EXPECT_NE(message_of([&] { s.init(cfg); }).find("not empty, and no series"), std::string::npos);
  fs::remove(s.state + "/notes.txt");
  const auto r = s.init(cfg);
  EXPECT_EQ(test::read_text(s.state + "/config.yaml"), cfg.as_run_yaml);
  const std::string u1 = test::read_text(r.out_path);
  EXPECT_EQ(u1.substr(0, u1.find('\n')), "time_s,reference_offset_1,feedforward_V");
  s.init(cfg);  // again, before any trial: trial 1's update again
  EXPECT_EQ(test::read_text(r.out_path), u1);
  test::RecordedTarget target(cfg);
  target.run(1, r.out_path);
  s.learn(cfg, target.export_trial(s.root + "/t1.csv"));
  EXPECT_NE(message_of([&] { s.init(cfg); }).find("already a series of this config, recorded up to trial 1"), std::string::npos);
  // --out elsewhere; a directory that does not exist is refused first.
  supervisor::LearnStep step;
  step.state_dir = s.state;
  step.recorded_trial = s.root + "/t1.csv";
  step.out = s.root + "/nowhere/u.csv";
  EXPECT_NE(message_of([&] { supervisor::learn_step(cfg, step); }).find("no such directory"), std::string::npos);
}

TEST(LearnSeries, LawsOfTheServoLoopAreRefused) {
  EXPECT_EQ(supervisor::learn_refusal(test::shipped_config("ch3_ilc_pmlm.yaml", {})), "");
  EXPECT_NE(supervisor::learn_refusal(test::shipped_config("ch3_rbf_ilc_pmlm.yaml", {})).find("online RBF"),
            std::string::npos);
  EXPECT_NE(supervisor::learn_refusal(test::shipped_config("ch4_pid_tune_lpm.yaml", {})).find("task tune_pid"),
            std::string::npos);
  EXPECT_NE(supervisor::learn_refusal(test::shipped_config("ch2_pid_pmlm.yaml", {})).find("learns nothing"),
            std::string::npos);
  Series s;
  EXPECT_NE(message_of([&] { s.init(test::shipped_config("ch3_rbf_pmlm.yaml", {})); }).find("iterum learn supports"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(s.state));
}
