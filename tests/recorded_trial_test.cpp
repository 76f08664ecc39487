#include "supervisor/recorded_trial.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "recorded_target.hpp"
#include "test_util.hpp"

using namespace iterum;

namespace {
// Chapter 3's PMLM config cut to 11 samples (h = 0.5 ms, 5 ms of motion), output in um.
config::ExperimentConfig pmlm_short() {
  return test::shipped_config("ch3_ilc_pmlm.yaml", {"trajectory.move_time_s=0.0025"});
}

struct Scratch {
  std::string dir = test::scratch_dir("recorded_trial");
  Scratch() {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~Scratch() { std::filesystem::remove_all(dir); }
  std::string file(const std::string& name, const std::string& text) const { return test::write_text(dir + "/" + name, text); }
};

// A well-formed recorded trial of n samples at h, starting at t0: x_d = k um, y = k/2 um, u = -k V.
std::string trial_text(int n, double h, double t0 = 0.0) {
  std::string s = "time_s,reference_um,output_um,input_V\n";
  char b[120];
  for (int k = 0; k < n; ++k) {
    std::snprintf(b, sizeof b, "%.10g,%d,%.17g,%d\n", t0 + k * h, k, k / 2.0, -k);
    s += b;
  }
  return s;
}

// text with its line `line` (1-based) replaced.
std::string with_line(const std::string& text, int line, const std::string& replacement) {
  std::size_t from = 0;
  for (int i = 1; i < line; ++i) from = text.find('\n', from) + 1;
  return text.substr(0, from) + replacement + text.substr(text.find('\n', from));
}

// The message of the RecordedTrialError `path` raises.
std::string error_of(const std::string& path, const config::ExperimentConfig& cfg) {
  try {
    supervisor::read_recorded_trial(path, cfg);
  } catch (const supervisor::RecordedTrialError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(RecordedTrial, ReadsTheColumnsByNameInThePlantsUnits) {
  const auto cfg = pmlm_short();
  ASSERT_EQ(cfg.samples_per_trial(), 11);
  Scratch s;
  // What a Windows tool exports: a byte-order mark, \r\n, quoted names, a comment, the
  // columns in another order, an extra column, a target clock that does not start at 0.
  std::string text = "\xEF\xBB\xBF# exported by ControlDesk\r\n\"output_um\",input_V,time_s,extra,reference_um\r\n";
  for (int k = 0; k < 11; ++k) {
    char b[120];
    std::snprintf(b, sizeof b, "%g, %d ,%.10g,7,%d\r\n", 1.5 * k, -k, 12.5 + k * 0.0005, 2 * k);
    text += b;
  }
  const auto r = supervisor::read_recorded_trial(s.file("t.csv", text + "\r\n"), cfg);
  ASSERT_EQ(r.output_m.size(), 11);
  EXPECT_DOUBLE_EQ(r.output_m[4], 6e-6);  // 6 um
  EXPECT_DOUBLE_EQ(r.reference_m[10], 20e-6);
  EXPECT_EQ(r.input_V[3], -3.0);
  ASSERT_EQ(r.ignored_columns.size(), 1u);
  EXPECT_EQ(r.ignored_columns[0], "extra");
}

TEST(RecordedTrial, ABadFileIsNamedByFileLineAndColumn) {
  const auto cfg = pmlm_short();
  Scratch s;
  const std::string good = trial_text(11, 0.0005);
  EXPECT_EQ(error_of(s.file("good.csv", good), cfg), "(no error)");

  // Line 5 is sample k = 3.
  EXPECT_EQ(error_of(s.file("nan.csv", with_line(good, 5, "0.0015,3,abc,-3")), cfg),
            s.dir + "/nan.csv:5: output_um: 'abc' is not a finite number");
  EXPECT_EQ(error_of(s.file("nan2.csv", with_line(good, 5, "0.0015,3,1.5,nan")), cfg),
            s.dir + "/nan2.csv:5: input_V: 'nan' is not a finite number");
  EXPECT_EQ(error_of(s.file("fields.csv", with_line(good, 5, "0.0015,3,1.5")), cfg),
            s.dir + "/fields.csv:5: 3 fields, the header (line 1) names 4");

  EXPECT_EQ(error_of(s.file("missing.csv", "time_s,reference_um,output_mm,input_V\n0,0,0,0\n"), cfg),
            s.dir + "/missing.csv:1: no column output_um (the header names time_s, reference_um, output_mm, input_V)");
  EXPECT_NE(error_of(s.file("twice.csv", "time_s,time_s\n"), cfg).find("twice.csv:1: column 'time_s' appears twice"),
            std::string::npos);
  EXPECT_NE(error_of(s.file("empty.csv", "\n# nothing\n"), cfg).find("no header line"), std::string::npos);
  EXPECT_NE(error_of(s.dir + "/absent.csv", cfg).find("absent.csv: cannot read"), std::string::npos);

  // N + 1 samples, no fewer and no more: the first sample past the trial is named.
  EXPECT_EQ(error_of(s.file("short.csv", trial_text(10, 0.0005)), cfg),
            s.dir + "/short.csv:11: 10 samples, the config's trial has 11 (k = 0..10 at h = 0.0005 s)");
  EXPECT_EQ(error_of(s.file("long.csv", trial_text(13, 0.0005)), cfg),
            s.dir + "/long.csv:13: 13 samples, the config's trial has 11 (k = 0..10 at h = 0.0005 s): the first "
                    "sample past it is here");
  // Another sample time, or a gap.
  EXPECT_EQ(error_of(s.file("h.csv", trial_text(11, 0.001)), cfg),
            s.dir + "/h.csv:3: time_s: 0.001 is not t_0 + k h = 0.0005 (k = 1, h = 0.0005 s, the config's sample time)");
  EXPECT_NE(error_of(s.file("gap.csv", with_line(good, 9, "0.0036,7,3.5,-7")), cfg)
                .find("gap.csv:9: time_s: 0.0036 is not t_0 + k h = 0.0035 (k = 7"),
            std::string::npos);
  // Time stamps a target rounds (well within 0.1 % of h) are its samples all the same.
  EXPECT_EQ(error_of(s.file("rounded.csv", with_line(good, 9, "0.00350000001,7,3.5,-7")), cfg), "(no error)");
}

TEST(RecordedTrial, AnUpdateFileReadsBackBitForBit) {
  const auto cfg = test::shipped_config("ch3_ilc_pmlm.yaml", {"trajectory.move_time_s=0.0025", "experiment.output_unit=m"});
  Scratch s;
  roles::LearningUpdate u;
  u.reference_offset_m = Eigen::VectorXd::Random(11) * 1e-5;
  const std::string csv = supervisor::update_csv(cfg, u);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "time_s,reference_offset_m,feedforward_V");
  const auto back = supervisor::read_update_csv(s.file("u.csv", csv), cfg);
  EXPECT_EQ(back.reference_offset_m, u.reference_offset_m);  // %.17g: exact
  EXPECT_EQ(back.feedforward_V, Eigen::VectorXd::Zero(11));  // a column the law leaves alone: zeros
  // In um the offset is written scaled (a trial_NNN.csv's unit), and read back within an ulp or so.
  const auto um = pmlm_short();
  const auto back_um = supervisor::read_update_csv(s.file("um.csv", supervisor::update_csv(um, u)), um);
  EXPECT_TRUE(back_um.reference_offset_m.isApprox(u.reference_offset_m, 1e-15));
  // Gains or a replaced reference are not signals a target loads.
  roles::LearningUpdate gains;
  gains.pid_gains = Eigen::Vector3d(1, 0, 0.1);
  EXPECT_THROW(supervisor::update_csv(cfg, gains), std::invalid_argument);
  u.feedforward_V = Eigen::VectorXd::Zero(5);
  EXPECT_THROW(supervisor::update_csv(cfg, u), std::invalid_argument);
}

TEST(RecordedTrial, ATrialExportedReadsBackAsItsRecord) {
  const auto cfg = test::shipped_config("ch3_ilc_pmlm.yaml", {"trajectory.move_time_s=0.0025", "experiment.output_unit=m"});
  Scratch s;
  test::RecordedTarget target(cfg);
  supervisor::write_file_atomically(s.dir + "/u.csv", supervisor::update_csv(cfg, {}));
  const roles::TrialData& d = target.run(1, s.dir + "/u.csv");
  const auto r = supervisor::read_recorded_trial(target.export_trial(s.dir + "/t.csv"), cfg);
  EXPECT_EQ(r.reference_m, d.reference_m);
  EXPECT_EQ(r.output_m, d.position_m);
  EXPECT_EQ(r.input_V, d.control_V);
  EXPECT_GT(d.position_m.cwiseAbs().maxCoeff(), 0.0);  // the plant moved: the comparison says something
}
