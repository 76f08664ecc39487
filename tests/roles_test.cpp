// The experiment of section 3.4 through the role objects, in microseconds per step:
// the equations wired as the nodes wire them, checked against the thesis' figures.
#include "components/roles.hpp"

#include <gtest/gtest.h>

#include "components/config.hpp"
#include "supervisor/experiment.hpp"
#include "test_util.hpp"

using namespace iterum;

namespace {
std::vector<supervisor::TrialSummary> run(const config::ExperimentConfig& cfg) {
  supervisor::Experiment exp(cfg, "", nullptr);
  roles::PlantRole plant(cfg);
  roles::ControllerRole ctl(cfg);
  roles::LearningUpdate u = exp.initial_update();
  for (int trial = 1; trial <= cfg.trials; ++trial) {
    plant.begin_trial(trial);
    ctl.begin_trial(trial, u);
    for (int k = 0; k < ctl.samples_per_trial(); ++k) {
      const double v = ctl.step(k, plant.measure_m());
      if (k + 1 < ctl.samples_per_trial()) plant.apply(v);
    }
    exp.record(ctl.record());
    if (trial < cfg.trials) u = *exp.learn(ctl.record(), trial + 1, nullptr);
  }
  return exp.trials();
}
}  // namespace

TEST(Section3_4, StandardControllerTrialOneWithinTwentyPercent) {
  auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml",
                                 config::parse_overrides({"experiment.trials=1"}));
  const auto t = run(cfg);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NEAR(t[0].metrics.e_max, 20.49, 0.2 * 20.49) << "thesis e_MAX = 20.49 um";
  EXPECT_NEAR(t[0].metrics.e_rms, 11.63, 0.2 * 11.63) << "thesis e_RMS = 11.63 um";
}

TEST(Section3_4, IlcOnlyErmsFallsEveryTrial) {
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml");
  const auto t = run(cfg);
  ASSERT_EQ(t.size(), 20u);
  for (std::size_t i = 1; i < t.size(); ++i) {
    EXPECT_LT(t[i].metrics.e_rms, t[i - 1].metrics.e_rms) << "trial " << t[i].trial;
  }
  EXPECT_LT(t.back().metrics.e_rms, 0.2 * t.front().metrics.e_rms);
}

TEST(Roles, DeterministicAndUpdateLengthChecked) {
  auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml",
                                 config::parse_overrides({"experiment.trials=3", "experiment.sample_time_s=0.002"}));
  const auto a = run(cfg), b = run(cfg);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].metrics.e_rms, b[i].metrics.e_rms);  // bit for bit
  }
  roles::ControllerRole ctl(cfg);
  roles::LearningUpdate wrong;
  wrong.reference_offset_m = Eigen::VectorXd::Zero(7);
  EXPECT_THROW(ctl.begin_trial(1, wrong), std::invalid_argument);
}
