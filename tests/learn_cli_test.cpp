// iterum learn through the shipped binary (ITERUM_BIN, set by ctest): a ten-trial series on a
// simulated target, the binary called between its trials, gives the figures (trials.csv) and
// the signals (trial_NNN.csv) of `iterum run --mode inprocess` of the same config, and a bad
// recorded trial exits 2 naming file, line and column, and changes nothing.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "recorded_target.hpp"
#include "supervisor/experiment.hpp"
#include "supervisor/journal.hpp"
#include "supervisor/run_reader.hpp"
#include "test_util.hpp"

using namespace iterum;
namespace fs = std::filesystem;

namespace {
struct Cmd {
  int rc = -1;
  std::string out;  // stdout and stderr
};

Cmd sh(const std::string& command) {
  Cmd c;
  std::FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return c;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) c.out.append(buf, n);
  const int status = ::pclose(p);
  c.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return c;
}

std::string g(double v, int digits) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}
}  // namespace

TEST(LearnCli, ATenTrialSeriesOnATargetMatchesTheInprocessRun) {
  const char* bin = std::getenv("ITERUM_BIN");
  if (!bin) GTEST_SKIP() << "ITERUM_BIN not set (ctest sets it)";
  const std::string root = test::scratch_dir("learn_cli");
  fs::remove_all(root);
  fs::create_directories(root);
  // Chapter 3's P-type ILC on the reference, 1 s trials, the signals in metres (the plant's
  // unit: the files then carry its numbers exactly).
  const std::string config = test::source_dir() + "/configs/ch3_ilc_pmlm.yaml";
  const std::vector<std::string> sets{"experiment.trials=10", "experiment.output_unit=m", "trajectory.move_time_s=0.5"};
  std::string args = " " + config;
  for (const auto& s : sets) args += " --set " + s;
  const auto cfg = config::load_config(config, config::parse_overrides(sets));

  const Cmd run = sh(std::string(bin) + " run" + args + " --mode inprocess --out " + root + "/run");
  ASSERT_EQ(run.rc, 0) << run.out;

  const std::string state = root + "/series";
  const std::string learn = std::string(bin) + " learn" + args + " --state " + state;
  Cmd step = sh(learn + " --init");
  ASSERT_EQ(step.rc, 0) << step.out;
  EXPECT_NE(step.out.find("trial 1's update -> " + state + "/update_001.csv"), std::string::npos) << step.out;
  test::RecordedTarget target(cfg);
  for (int trial = 1; trial <= cfg.trials; ++trial) {
    const std::string update = state + "/" + supervisor::trial_file("update", trial);
    target.run(trial, update);
    const std::string recorded = target.export_trial(root + "/" + supervisor::trial_file("recorded", trial));
    if (trial == 4) {  // a bad export first: exit 2, file:line: column, nothing changed
      const std::string journal = test::read_text(state + "/state/journal.txt");
      std::string text = test::read_text(recorded);
      const std::size_t line3 = text.find('\n', text.find('\n') + 1) + 1;
      const std::size_t output_at = text.find(',', text.find(',', line3) + 1) + 1;
      text.replace(output_at, text.find(',', output_at) - output_at, "1.2.3");
      test::write_text(root + "/bad.csv", text);
      const Cmd bad = sh(learn + " --trial " + root + "/bad.csv");
      EXPECT_EQ(bad.rc, 2) << bad.out;
      EXPECT_NE(bad.out.find(root + "/bad.csv:3: output_m: '1.2.3' is not a finite number"), std::string::npos) << bad.out;
      EXPECT_EQ(test::read_text(state + "/state/journal.txt"), journal);
      EXPECT_FALSE(fs::exists(state + "/update_005.csv"));
    }
    step = sh(learn + " --trial " + recorded);
    ASSERT_EQ(step.rc, 0) << step.out;
    EXPECT_NE(step.out.find("trial " + std::to_string(trial) + "/10  e_max = "), std::string::npos) << step.out;
  }
  EXPECT_NE(step.out.find("the series is complete (10 trials)"), std::string::npos) << step.out;

  // The figures: each journaled record through the run's own Experiment::record, to the
  // digits of trials.csv; the signals: the output and the learned offset, to trial_NNN.csv's.
  const supervisor::SupervisorJournal journal(state, cfg.digest, 0, 1);
  supervisor::Experiment figures(cfg, "", nullptr);
  const auto table = supervisor::read_numeric_csv(root + "/run/trials.csv");
  ASSERT_EQ(table.rows(), 10);
  for (int trial = 1; trial <= cfg.trials; ++trial) {
    const roles::TrialData d = journal.load(trial);
    const auto s = figures.record(d);
    const auto k = static_cast<Eigen::Index>(trial - 1);
    EXPECT_EQ(g(s.metrics.e_max, 17), g(table.values[static_cast<std::size_t>(table.column("e_max_m"))][k], 17)) << trial;
    EXPECT_EQ(g(s.metrics.e_rms, 17), g(table.values[static_cast<std::size_t>(table.column("e_rms_m"))][k], 17)) << trial;
    const auto csv = supervisor::read_numeric_csv(root + "/run/" + supervisor::trial_file("trial", trial));
    const auto& position = csv.values[static_cast<std::size_t>(csv.column("position_m"))];
    const auto& x_ilc = csv.values[static_cast<std::size_t>(csv.column("x_ilc_m"))];
    const auto update = supervisor::read_update_csv(state + "/" + supervisor::trial_file("update", trial), cfg);
    ASSERT_EQ(position.size(), d.samples());
    int differ = 0;
    for (Eigen::Index i = 0; i < d.samples(); ++i) {
      differ += g(d.position_m[i], 10) != g(position[i], 10);
      differ += g(update.reference_offset_m[i], 10) != g(x_ilc[i], 10);
    }
    EXPECT_EQ(differ, 0) << "trial " << trial;
  }
  EXPECT_GT(table.values[1][0], 2.0 * table.values[1][9]);  // e_max fell: the trials are not all alike
  fs::remove_all(root);
}
