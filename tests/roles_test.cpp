// The role objects as the nodes and the in-process runner wire them.
#include "components/roles.hpp"

#include <gtest/gtest.h>

#include "components/config.hpp"
#include "supervisor/inprocess.hpp"
#include "test_util.hpp"

using namespace iterum;

TEST(Roles, DeterministicBitForBit) {
  auto cfg = config::load_config(test::source_dir() + "/configs/ch3_rbf_ilc_pmlm.yaml",
                                 config::parse_overrides({"experiment.trials=3", "experiment.sample_time_s=0.002"}));
  supervisor::Experiment a(cfg, "", nullptr), b(cfg, "", nullptr);
  ASSERT_EQ(supervisor::run_trials(cfg, a), 3);
  ASSERT_EQ(supervisor::run_trials(cfg, b), 3);
  for (std::size_t i = 0; i < a.trials().size(); ++i) {
    EXPECT_EQ(a.trials()[i].metrics.e_rms, b.trials()[i].metrics.e_rms);  // bit for bit
    EXPECT_EQ(a.trials()[i].metrics.e_max, b.trials()[i].metrics.e_max);
  }
}

TEST(Roles, UpdateOfTheWrongLengthIsRefused) {
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml");
  roles::ControllerRole ctl(cfg);
  roles::LearningUpdate wrong;
  wrong.reference_offset_m = Eigen::VectorXd::Zero(7);
  EXPECT_THROW(ctl.begin_trial(1, wrong), std::invalid_argument);
  EXPECT_FALSE(roles::update_fits(wrong, ctl.samples_per_trial()));
}

TEST(Roles, OnlineRbfOffsetIsRecordedAndCarriesOver) {
  auto cfg = config::load_config(test::source_dir() + "/configs/ch3_rbf_pmlm.yaml",
                                 config::parse_overrides({"experiment.trials=2", "experiment.sample_time_s=0.002"}));
  supervisor::Experiment exp(cfg, "", nullptr);
  roles::TrialData last;
  supervisor::run_trials(cfg, exp, nullptr, &last);
  EXPECT_EQ(last.trial, 2);
  EXPECT_GT(last.rbf_offset_m.cwiseAbs().maxCoeff(), 1e-6);  // trial 2 starts with trial 1's weights
  EXPECT_NE(last.rbf_offset_m[0], 0.0);
  EXPECT_TRUE(last.reference_offset_m.isZero(0.0));  // no ILC in the RBF-only scheme
}

TEST(Roles, InitialStateErrorAndDisturbancesAreConfigOptionsOfEveryPlant) {
  const std::string dir = test::source_dir() + "/configs/";
  // A motor: the position at the start of each trial is off by a seeded Gaussian error.
  auto motor = config::load_config(dir + "ch3_ilc_pmlm.yaml",
                                   config::parse_overrides({"plant.initial_state_error.std_dev=1.0e-5",
                                                            "plant.initial_state_error.seed=3"}));
  roles::PlantRole a(motor), b(motor);
  const double first = a.measure_m();
  EXPECT_NE(first, 0.0);
  EXPECT_EQ(first, b.measure_m());  // the same seed, the same error
  a.apply(0.0);
  a.begin_trial(2);
  EXPECT_NE(a.measure_m(), first);  // a new error at the next reset
  // An LTI plant: a configured x0, and an input disturbance that reaches the output.
  auto lti = config::load_config(dir + "ch6_pilc_none.yaml",
                                 config::parse_overrides({"plant.initial_state=[0, 0, 1.0e-3, 0]"}));
  roles::PlantRole p(lti);
  EXPECT_NEAR(p.measure_m(), 2.144e11 * 1.0e-3, 1e-3);  // y = K x3 in the cascade form
  auto dist = config::load_config(dir + "ch6_pilc_none.yaml",
                                  config::parse_overrides({"plant.input_disturbance.amplitude=1",
                                                           "plant.input_disturbance.frequency_rad_s=6.28"}));
  roles::PlantRole q(dist), r(config::load_config(dir + "ch6_pilc_none.yaml"));
  for (int k = 0; k < 20; ++k) {
    q.apply(0.0);
    r.apply(0.0);
  }
  EXPECT_NE(q.measure_m(), r.measure_m());
  EXPECT_EQ(r.measure_m(), 0.0);
}
