// Several axes: the config's axes: list, the roles with one value per axis, the per-axis laws.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/config.hpp"
#include "core/roles.hpp"
#include "supervisor/experiment.hpp"
#include "supervisor/inprocess.hpp"
#include "test_util.hpp"

using namespace iterum;

namespace {
std::string xy() { return test::source_dir() + "/configs/xy_lti_ilc.yaml"; }

std::string shipped_xy() { return test::read_text(xy()); }

std::string error_of(const std::string& yaml, const config::Overrides& o = {}) {
  return test::config_error_of(test::scratch_dir("axes"), yaml, o);
}

std::string replaced(const std::string& s, const std::string& from, const std::string& to) {
  return test::replaced_once(s, from, to);
}
}  // namespace

TEST(Axes, EachAxisIsTheTopLevelWithItsOverrides) {
  const auto cfg = config::load_config(xy());
  ASSERT_EQ(cfg.axes(), 2);
  EXPECT_EQ(cfg.axis(0).axis_name, "x");
  EXPECT_EQ(cfg.axis(1).axis_name, "y");
  EXPECT_EQ(cfg.axis(0).plant.lti.model.A.rows(), 2);
  // y's own plant and phase; everything else is the top level's.
  EXPECT_NE(cfg.axis(0).trajectory.phase_rad, cfg.axis(1).trajectory.phase_rad);
  EXPECT_EQ(cfg.axis(1).trajectory.amplitude, 10.0);
  EXPECT_EQ(cfg.axis(1).learning.norm_optimal.r_weight, 0.01);
  EXPECT_EQ(cfg.axis(1).signals.input, "drive");
  EXPECT_EQ(cfg.axis(0).samples_per_trial(), cfg.axis(1).samples_per_trial());
  // One axis: the config is its own axis 0.
  const auto one = config::load_config(test::source_dir() + "/configs/ch6_gradient_ilc_none.yaml");
  EXPECT_EQ(one.axes(), 1);
  EXPECT_EQ(&one.axis(0), &one);
}

TEST(Axes, BadAxesNameFileLineAndKey) {
  const std::string base = shipped_xy();
  EXPECT_NE(error_of(replaced(base, "  - name: y\n", "  - name: x\n")).find("'x' names two axes"), std::string::npos);
  EXPECT_NE(error_of(replaced(base, "  - name: y\n", "  - name: y\n    experiment: {trials: 3}\n"))
                .find("axes[1].experiment: not a section an axis overrides"),
            std::string::npos);
  // A trial of another length on one axis.
  const std::string e = error_of(replaced(base, "      phase_rad: -1.5707963267948966\n", "      phase_rad: -1.5707963267948966\n      period_s: 3.0\n"));
  EXPECT_NE(e.find("bad.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("every axis runs the same trial"), std::string::npos) << e;
  // An override's own error names the override's line.
  const std::string bad_tf = error_of(replaced(base, "        numerator: [8100]", "        numerator: [abc]"));
  const auto line = std::to_string(std::count(base.begin(), base.begin() + static_cast<long>(base.find("numerator: [8100]")), '\n') + 1);
  EXPECT_NE(bad_tf.find("bad.yaml:" + line + ":"), std::string::npos) << bad_tf;
  EXPECT_NE(error_of(replaced(base, "  - name: x\n", "  - name: x\n    learning: {law: gradient_ilc, gradient: {beta: 1}}\n"))
                .find("every axis learns with the same law"),
            std::string::npos);
}

TEST(Axes, PlantAndControllerCarryOneValuePerAxis) {
  const auto cfg = config::load_config(xy());
  roles::PlantRole plant(cfg);
  roles::ControllerRole ctl(cfg);
  ASSERT_EQ(plant.axes(), 2);
  ASSERT_EQ(ctl.axes(), 2);
  const int n = ctl.samples_per_trial();
  const auto& d = test::run_one_trial(plant, ctl);
  EXPECT_EQ(d.axes, 2);
  EXPECT_EQ(d.samples(), 2 * n);
  EXPECT_EQ(d.samples_per_axis(), n);
  // x = 10 sin, y = 10 - 10 cos: the references are each axis' own, one after the other.
  EXPECT_NEAR(d.reference_m[(n - 1) / 4], 10.0, 1e-9);
  EXPECT_NEAR(d.reference_m[n + (n - 1) / 2], 20.0, 1e-9);
  const auto x = roles::axis_slice(d, 0), yy = roles::axis_slice(d, 1);
  EXPECT_EQ(x.samples(), n);
  EXPECT_EQ(yy.reference_m[0], d.reference_m[n]);
  // No feedback, no learned input yet: the plant applied what the controller commanded
  // (zero), recorded at every sample but the last, where nothing is applied.
  EXPECT_EQ(d.applied_V.size(), 2 * n);
  EXPECT_EQ(d.applied_V.cwiseAbs().maxCoeff(), 0.0);
}

TEST(Axes, AppliedInputIsWhatThePlantAppliedAfterItsLimits) {
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml",
                                       config::parse_overrides({"plant.limits.input_max=5"}));
  roles::PlantRole plant(cfg);
  plant.begin_trial(1);
  EXPECT_EQ(plant.apply(4.0), 4.0);
  EXPECT_EQ(plant.apply(100.0), 5.0);
  EXPECT_EQ(plant.apply(-7.0), -5.0);
}

TEST(Axes, UpdatesAreStackedAxisByAxisAndSlicedBack) {
  roles::LearningUpdate a, b;
  a.feedforward_V = Eigen::Vector3d(1, 2, 3);
  b.feedforward_V = Eigen::Vector3d(4, 5, 6);
  b.reference_offset_m = Eigen::Vector3d(7, 8, 9);
  const auto s = roles::stacked({a, b}, 3);
  EXPECT_EQ(s.feedforward_V, (Eigen::VectorXd(6) << 1, 2, 3, 4, 5, 6).finished());
  EXPECT_EQ(s.reference_offset_m, (Eigen::VectorXd(6) << 0, 0, 0, 7, 8, 9).finished());  // none on x: zeros
  EXPECT_EQ(s.pid_gains.size(), 0);
  EXPECT_TRUE(roles::update_fits(s, 3, 2));
  EXPECT_FALSE(roles::update_fits(s, 3, 1));
  EXPECT_EQ(roles::axis_slice(s, 1, 2).feedforward_V, b.feedforward_V);
}

// Independent per-axis learning: each axis learns exactly as it would alone.
TEST(Axes, EachAxisLearnsAsItWouldAlone) {
  const auto cfg = config::load_config(xy(), config::parse_overrides({"experiment.trials=3"}));
  supervisor::Experiment both(cfg, "", nullptr);
  ASSERT_EQ(supervisor::run_trials(cfg, both), 3);
  for (int a = 0; a < 2; ++a) {
    const auto& alone_cfg = cfg.axis(a);
    config::ExperimentConfig one = alone_cfg;  // the axis as a config of its own
    one.axis_configs.clear();
    one.axis_name.clear();
    supervisor::Experiment alone(one, "", nullptr);
    ASSERT_EQ(supervisor::run_trials(one, alone), 3);
    for (int t = 0; t < 3; ++t) {
      const auto& m = both.trials()[static_cast<std::size_t>(t)].axis_metrics.at(static_cast<std::size_t>(a));
      EXPECT_EQ(m.e_rms, alone.trials()[static_cast<std::size_t>(t)].metrics.e_rms) << "axis " << a << " trial " << t + 1;
      EXPECT_EQ(m.e_max, alone.trials()[static_cast<std::size_t>(t)].metrics.e_max);
    }
  }
  // And it learns: the norm-optimal ILC cuts both axes' error.
  EXPECT_LT(both.trials().back().metrics.e_rms, 0.2 * both.trials().front().metrics.e_rms);
}

// trajectory.type: file: the reference read from a CSV is the reference run.
TEST(Axes, AReferenceFromAFileRunsAsTheSameReferenceComputed) {
  const auto cfg = config::load_config(xy(), config::parse_overrides({"experiment.trials=2"}));
  const std::string dir = test::scratch_dir("axes");
  std::filesystem::create_directories(dir);
  std::string csv = "time_s,x_mm,y_mm\n";
  const auto x = roles::desired_trajectory(cfg.axis(0)), y = roles::desired_trajectory(cfg.axis(1));
  char row[128];
  for (std::size_t k = 0; k < x.size(); ++k) {
    std::snprintf(row, sizeof row, "%.17g,%.17g,%.17g\n", static_cast<double>(k) * cfg.sample_time_s, x[k].position_m,
                  y[k].position_m);
    csv += row;
  }
  test::write_text(dir + "/circle.csv", csv);
  std::string yaml = shipped_xy();
  yaml = replaced(yaml, "  type: sinusoid\n  start_m: 0\n  amplitude: 10              # mm\n  period_s: 2.0\n",
                  "  type: file\n  file: circle.csv\n");
  yaml = replaced(yaml, "  phase_rad: 0               # x = 10 sin(2 pi t / 2 s)\n", "");
  yaml = replaced(yaml, "    trajectory:\n      start_m: 10            # mm: y = 10 - 10 cos(2 pi t / 2 s)\n"
                  "      phase_rad: -1.5707963267948966\n", "");
  const std::string path = test::write_text(dir + "/from_file.yaml", yaml);
  const auto from_file = config::load_config(path, config::parse_overrides({"experiment.trials=2"}));
  EXPECT_EQ(from_file.samples_per_trial(), cfg.samples_per_trial());
  EXPECT_EQ(from_file.axis(1).trajectory.column, 2);
  supervisor::Experiment a(cfg, "", nullptr), b(from_file, "", nullptr);
  ASSERT_EQ(supervisor::run_trials(cfg, a), 2);
  ASSERT_EQ(supervisor::run_trials(from_file, b), 2);
  for (std::size_t t = 0; t < 2; ++t) EXPECT_EQ(a.trials()[t].metrics.e_rms, b.trials()[t].metrics.e_rms);

  // Bad files: the CSV's own file and line.
  const auto error_with = [&](const std::string& text) {
    test::write_text(dir + "/circle.csv", text);
    try {
      config::load_config(path);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_with("time_s,x,y\n0,1,2\n0.003,1,2\n").find("circle.csv:3: time 0.003 s, expected 0.002 s"),
            std::string::npos);
  EXPECT_NE(error_with("time_s,x,y\n0,1,2\n0.002,1\n").find("circle.csv:3: 2 values, the header has 3"), std::string::npos);
  EXPECT_NE(error_with("time_s,x,y\n0,1,2\n0.002,abc,2\n0.004,1,2\n").find("circle.csv:3: 'abc' is not a finite number"), std::string::npos);
  EXPECT_NE(error_with("t,x,y\n").find("circle.csv:1: the header must begin with time_s"), std::string::npos);
  EXPECT_NE(error_with("time_s,x\n0,1\n0.002,1\n0.004,1\n").find("no value column 2"), std::string::npos);
}

// A key missing from a section an axis overrides (the merged section has no line of its
// own) is named with the top level's section line (the fuzz test found it).
TEST(Axes, AMissingKeyOfAnOverriddenSectionNamesALine) {
  const std::string base = shipped_xy();
  const std::string e = error_of(replaced(base, "  amplitude: 10              # mm\n", ""));
  const auto line = std::to_string(std::count(base.begin(), base.begin() + static_cast<long>(base.find("  type: sinusoid\n")), '\n') + 1);
  EXPECT_NE(e.find("bad.yaml:" + line + ": trajectory.amplitude: required value is missing (axes[0])"), std::string::npos) << e;
}
