#include "supervisor/results.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "test_util.hpp"

using namespace iterum;

TEST(Results, AtomicWriteLeavesNoTemporaryFile) {
  const std::string dir = test::scratch_dir("atomic");
  std::filesystem::create_directories(dir);
  supervisor::write_file_atomically(dir + "/a.txt", "one");
  supervisor::write_file_atomically(dir + "/a.txt", "two");
  EXPECT_EQ(test::read_text(dir + "/a.txt"), "two");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  EXPECT_THROW(supervisor::write_file_atomically(dir + "/missing/a.txt", "x"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(Results, TrialFilesAndTable) {
  auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml",
                                 config::parse_overrides({"experiment.sample_time_s=0.5"}));
  const std::string dir = test::scratch_dir("results");
  std::filesystem::remove_all(dir);
  supervisor::ResultsWriter w(dir, cfg);
  roles::TrialData d;
  d.trial = 1;
  const int n = cfg.samples_per_trial();
  d.reference_m = Eigen::VectorXd::Constant(n, 1e-3);
  d.reference_offset_m = Eigen::VectorXd::Constant(n, 2e-6);
  d.rbf_offset_m = Eigen::VectorXd::Constant(n, 1e-6);
  d.position_m = Eigen::VectorXd::Constant(n, 0.99e-3);
  d.feedback_V = Eigen::VectorXd::Constant(n, 0.25);
  d.feedforward_V = Eigen::VectorXd::Constant(n, 0.25);
  d.control_V = Eigen::VectorXd::Constant(n, 0.5);
  d.applied_V = Eigen::VectorXd::Constant(n, 0.4);
  supervisor::TrialSummary s;
  s.trial = 1;
  s.metrics = {10.0, 10.0};
  w.write_trial(d, s);
  w.write_summary("inprocess", 1.0, "complete");
  const std::string table = test::read_text(dir + "/trials.csv");
  EXPECT_EQ(table.rfind("trial,e_max_um,e_rms_um", 0), 0u);
  EXPECT_NE(table.find("\n1,10,10,0,0,0,0\n"), std::string::npos) << table;
  const std::string trial = test::read_text(dir + "/trial_001.csv");
  // No RBF in this config: no x_rbf column (the adjusted reference still holds every offset).
  EXPECT_EQ(trial.rfind("time_s,reference_um,adjusted_reference_um,position_um,error_um,control_V,applied_V,x_ilc_um,"
                        "feedback_V,feedforward_V\n", 0), 0u);
  EXPECT_NE(trial.find("\n0.5,1000,1003,990,10,0.5,0.4,2,0.25,0.25\n"), std::string::npos) << trial;
  EXPECT_EQ(test::read_text(dir + "/config.yaml"), cfg.as_run_yaml);
  EXPECT_NE(test::read_text(dir + "/summary.json").find("\"status\": \"complete\""), std::string::npos);
  std::filesystem::remove_all(dir);
}

// The columns say what the config's signals are, and only those it can make non-zero.
TEST(Results, ColumnsNamedByTheConfig) {
  const auto rc = config::load_config(test::source_dir() + "/configs/ch5_rc_delay.yaml");
  // Repetitive control on an LTI plant, no feedback law, learning the input.
  EXPECT_EQ(supervisor::trial_columns(rc),
            (std::vector<std::string>{"time_s", "reference_1", "adjusted_reference_1", "output_1", "error_1", "input_1",
                                      "applied_1", "feedforward_1"}));
  const auto ram = config::load_config(
      test::source_dir() + "/configs/ch6_pilc_none.yaml",
      config::parse_overrides({"experiment.output_unit=bar", "signals.output=pressure", "signals.input=valve"}));
  EXPECT_EQ(supervisor::trial_columns(ram)[3], "pressure_bar");
  EXPECT_EQ(supervisor::trial_columns(ram)[5], "valve_1");
  const auto rbf = config::load_config(test::source_dir() + "/configs/ch3_rbf_ilc_pmlm.yaml");
  EXPECT_EQ(supervisor::trial_columns(rbf),
            (std::vector<std::string>{"time_s", "reference_um", "adjusted_reference_um", "position_um", "error_um",
                                      "control_V", "applied_V", "x_ilc_um", "x_rbf_um", "feedback_V", "feedforward_V"}));
}
