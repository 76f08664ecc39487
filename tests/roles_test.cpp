// The role objects as the nodes and the in-process runner wire them.
#include "core/roles.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/config.hpp"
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

TEST(Roles, PlantSaturatesTheInputAndCountsIt) {
  auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml",
                                 config::parse_overrides({"plant.limits.input_max=5"}));
  roles::PlantRole plant(cfg);
  plant.begin_trial(1);
  plant.apply(4.0);  // within the rail
  EXPECT_EQ(plant.limit_counts().saturated, 0);
  // 100 V clipped to 5 V: the same motion as applying 5 V.
  roles::PlantRole same(cfg);
  same.begin_trial(1);
  same.apply(4.0);
  plant.apply(100.0);
  same.apply(5.0);
  EXPECT_EQ(plant.limit_counts().saturated, 1);
  EXPECT_EQ(plant.measure_m(), same.measure_m());
  plant.begin_trial(2);
  EXPECT_EQ(plant.limit_counts().saturated, 0);  // per trial
}

TEST(Roles, PmlmForceLimitClipsTheDriveForce) {
  // 1300 N peak: at rest, u = 320 V would give K_f/R u = 2476 N; clipped to 1300 N.
  auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml");
  roles::PlantRole plant(cfg);
  plant.begin_trial(1);
  plant.apply(320.0);
  EXPECT_EQ(plant.limit_counts().saturated, 1);
  const double h = cfg.sample_time_s;
  const double x = plant.measure_m();
  // One sample at most 1300 N / 5.4 kg from rest: x <= a h^2 / 2.
  EXPECT_LE(x, 0.5 * 1300.0 / 5.4 * h * h * 1.0001);
  EXPECT_GT(x, 0.5 * 1200.0 / 5.4 * h * h);  // friction and ripple take a little
}

TEST(Roles, EndStopHaltsTheAxisAndCountsEverySampleAgainstIt) {
  auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml",
                                 config::parse_overrides({"plant.limits.end_stops_m=[-0.001, 0.31]"}));
  roles::PlantRole plant(cfg);
  plant.begin_trial(1);
  for (int k = 0; k < 200; ++k) plant.apply(-20.0);  // drive into the lower stop
  EXPECT_DOUBLE_EQ(plant.measure_m(), -0.001);
  EXPECT_GT(plant.limit_counts().end_stop, 100);
  const int against = plant.limit_counts().end_stop;
  plant.apply(20.0);  // pulling away leaves the stop
  EXPECT_GT(plant.measure_m(), -0.001);
  EXPECT_EQ(plant.limit_counts().end_stop, against);
}

TEST(Roles, LearningGuardStopsADivergingLawAndKeepsTheLastGoodUpdate) {
  // Chapter 5's usual RC diverges slowly (factor 1.038 per two cycles): a bound of 1.5x
  // trial 1's e_RMS stops it; without the guard e_RMS keeps growing.
  const std::string f = test::source_dir() + "/configs/ch5_rc_usual_delay.yaml";
  auto guarded = config::load_config(f, config::parse_overrides({"experiment.trials=50", "learning.guard.max_error_growth=1.5"}));
  auto free = config::load_config(f, config::parse_overrides({"experiment.trials=50", "learning.guard.max_error_growth=1e9"}));
  supervisor::Experiment a(guarded, "", nullptr), b(free, "", nullptr);
  supervisor::run_trials(guarded, a);
  supervisor::run_trials(free, b);
  ASSERT_EQ(a.guard_events().size(), 1u);
  EXPECT_NE(a.guard_events()[0].reason.find("learning stops"), std::string::npos);
  const double first = a.trials().front().metrics.e_rms;
  double worst = 0;
  for (const auto& t : a.trials()) worst = std::max(worst, t.metrics.e_rms);
  EXPECT_LT(worst, 1.6 * first);                         // bounded near the guard
  EXPECT_EQ(a.trials()[48].metrics.e_rms, a.trials()[49].metrics.e_rms);  // the same input every period since
  EXPECT_GT(b.trials().back().metrics.e_rms, 2.5 * first);  // unguarded: still growing
  EXPECT_TRUE(b.guard_events().empty());
}

// A real-time trial in which the plant held more than 1 % of its actuations measured the
// transport (a stalled host or link), not the law: it is not learned from and not judged, so
// one hiccup no longer stops learning for the rest of the run (multihost_realtime_lossy_learner
// failed so under load: 104 held actuations, e_RMS 136x trial 1's, learning stopped).
TEST(Roles, ATrialOfLateActuationsIsNeitherLearnedFromNorJudged) {
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml",
                                       config::parse_overrides({"experiment.sample_time_s=0.002"}));
  supervisor::Experiment exp(cfg, "", nullptr);
  roles::PlantRole plant(cfg);
  roles::ControllerRole ctl(cfg);
  auto trial = [&](int t, const roles::LearningUpdate& u) {
    plant.begin_trial(t);
    ctl.begin_trial(t, u);
    for (int k = 0; k < ctl.samples_per_trial(); ++k) {
      const double v = ctl.step(k, plant.measure_m());
      if (k + 1 < ctl.samples_per_trial()) plant.apply(v);
    }
    return ctl.record();
  };
  roles::TrialData d1 = trial(1, exp.initial_update());
  exp.record(d1);
  const auto u2 = exp.learn(d1, 2, nullptr);
  ASSERT_TRUE(u2);
  roles::TrialData d2 = trial(2, *u2);
  d2.held_actuations = static_cast<int>(d2.samples() / 100) + 1;  // just beyond 1 %
  d2.position_m.array() += 0.05;                                   // and a wild error with them
  exp.record(d2);
  std::string why;
  EXPECT_FALSE(exp.learn(d2, 3, &why));
  EXPECT_NE(why.find("actuations held (late): its error is the transport's"), std::string::npos) << why;
  EXPECT_TRUE(exp.guard_events().empty());  // not judged: learning goes on
  roles::TrialData d3 = trial(3, exp.last_good_update(3));
  exp.record(d3);
  EXPECT_TRUE(exp.learn(d3, 4, nullptr));
}

TEST(Roles, TakeRecordHandsTheTrialOutWithoutCopyingAndTheNextTrialIsUnchanged) {
  auto cfg = config::load_config(test::source_dir() + "/configs/ch3_rbf_ilc_pmlm.yaml",
                                 config::parse_overrides({"experiment.sample_time_s=0.002"}));
  roles::ControllerRole a(cfg), b(cfg);
  const int n = a.samples_per_trial();
  roles::LearningUpdate none;
  auto run_trial = [&](roles::ControllerRole& c, int trial) {
    c.begin_trial(trial, none);
    for (int k = 0; k < n; ++k) c.step(k, 1e-6 * std::sin(0.01 * k + trial));
  };
  roles::TrialData spare = a.record();
  run_trial(a, 1);
  run_trial(b, 1);
  const double* buffer = a.record().position_m.data();
  a.take_record(spare);
  EXPECT_EQ(spare.position_m.data(), buffer);  // the buffers changed hands, nothing was copied
  EXPECT_EQ(spare.trial, 1);
  EXPECT_EQ(spare.position_m, b.record().position_m);
  EXPECT_EQ(spare.control_V, b.record().control_V);
  // Trial 2 fills the exchanged buffers exactly as a controller that kept its own.
  run_trial(a, 2);
  run_trial(b, 2);
  EXPECT_EQ(a.record().control_V, b.record().control_V);
  EXPECT_EQ(a.record().rbf_offset_m, b.record().rbf_offset_m);
  EXPECT_EQ(spare.trial, 1);  // the handed-out record is untouched by trial 2

  roles::TrialData wrong = spare;
  wrong.feedback_V.resize(3);
  EXPECT_THROW(a.take_record(wrong), std::invalid_argument);
}

// What an Experiment reports goes to its observer, in the sentences the logs and the
// launcher show (no printing of its own).
TEST(Roles, ExperimentReportsTrialsAndGuardEventsToItsObserver) {
  struct Recorder : supervisor::ExperimentObserver {
    std::vector<int> trials;
    std::vector<std::string> guard;
    void trial_recorded(const supervisor::TrialSummary& s) override { trials.push_back(s.trial); }
    void guard_event(const supervisor::GuardEvent& e, const std::string& text) override {
      EXPECT_FALSE(e.reason.empty());
      guard.push_back(text);
    }
  } seen;
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch5_rc_usual_delay.yaml",
                                       config::parse_overrides({"experiment.trials=30", "learning.guard.max_error_growth=1.2"}));
  supervisor::Experiment exp(cfg, "", &seen);
  supervisor::run_trials(cfg, exp);
  EXPECT_EQ(seen.trials.size(), 30u);
  EXPECT_EQ(seen.trials.back(), 30);
  ASSERT_EQ(seen.guard.size(), 1u);
  EXPECT_EQ(seen.guard[0].rfind("learning guard: trial " + std::to_string(exp.guard_events()[0].trial) + ": e_RMS grew to ", 0), 0u)
      << seen.guard[0];
  EXPECT_NE(seen.guard[0].find("; the update applied before it stays"), std::string::npos);
}
