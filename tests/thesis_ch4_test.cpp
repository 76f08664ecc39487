// Chapter 4 as shipped: PID auto-tuning through ILC on the LPM, phases 1 and 2, through
// the role objects the nodes use.
#include <gtest/gtest.h>

#include "core/config.hpp"
#include "supervisor/inprocess.hpp"
#include "supervisor/tuning.hpp"
#include "test_util.hpp"

using namespace iterum;

TEST(Section4_3, IlcPhaseAndLeastSquaresPid2) {
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch4_pid_tune_lpm.yaml");
  supervisor::Experiment exp(cfg, "", nullptr);
  roles::TrialData last;
  ASSERT_EQ(supervisor::run_trials(cfg, exp, nullptr, &last), 23);
  auto t = exp.trials();
  t.resize(20);  // phase 1
  // PID1 alone: 12.9 um (the amplitude, 42.5 mm, was chosen to give it: a check of the set-up).
  EXPECT_NEAR(t[0].metrics.e_rms, 12.9, 0.05 * 12.9);
  // ILC trial 20: thesis 0.82 um.
  EXPECT_NEAR(t[19].metrics.e_rms, 0.82, 0.2 * 0.82);
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_LT(t[i].metrics.e_rms, t[i - 1].metrics.e_rms);
}

TEST(Section4_3, Pid2FromTheTwentiethTrial) {
  auto cfg = config::load_config(test::source_dir() + "/configs/ch4_pid_tune_lpm.yaml",
                                 config::parse_overrides({"experiment.trials=20", "tuning.ilc_trials=17"}));
  cfg.task = config::Task::kTrack;  // phase 1 only; the fit on its last trial
  supervisor::Experiment exp(cfg, "", nullptr);
  roles::TrialData last;
  ASSERT_EQ(supervisor::run_trials(cfg, exp, nullptr, &last), 20);
  // Phase 2: Kp2 within 5 % of the thesis' 0.7436 (Ki2, Kd2 differ: REPRODUCTION.md).
  const auto tuning = supervisor::tune_pid(cfg, last, Eigen::VectorXd::Zero(last.samples()));
  ASSERT_EQ(tuning.fit.status, learning::PidFitStatus::kOk);
  EXPECT_NEAR(tuning.fit.pid2.kp_V_per_um, 0.7436, 0.05 * 0.7436);
  EXPECT_LT(tuning.fit.pid2.kd_V_s_per_um, 0.0);  // the whole-cycle fit: friction reversals (REPRODUCTION.md)
  EXPECT_FALSE(tuning.usable());
}

TEST(Section4_3, Phase3TheTunedPidAloneIsTenTimesBetter) {
  // With the fit window that leaves the friction reversals out (not the thesis' choice; its
  // whole-cycle fit gives a negative Kd here), the validated PID alone beats PID1 > 10x.
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch4_pid_tune_lpm.yaml",
                                       config::parse_overrides({"tuning.fit_window_s=[0.1, 1.9]"}));
  supervisor::Experiment exp(cfg, "", nullptr);
  ASSERT_EQ(supervisor::run_trials(cfg, exp), 23);
  const auto& t = exp.trials();
  EXPECT_LT(t[20].metrics.e_rms, 0.1 * t[0].metrics.e_rms);  // thesis 12.9 -> 0.81 um
  EXPECT_LT(t[22].metrics.e_rms, t[21].metrics.e_rms);       // on the steps: tuned vs PID1
}

// Phase 3's validation trials are not learning: the learning guard does not judge them.
// PID1 alone on the step set-points (trial ilc + 2) has an e_RMS far beyond 10x trial 1's
// (937 um in the shipped config); before, the guard fired on it, the last trial never got
// its step set-points and re-ran the sinusoid, and step_response plotted that as the tuned PID.
TEST(Section4_3, Phase3ValidationTrialsAreNotJudgedByTheLearningGuard) {
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch4_pid_tune_lpm.yaml");
  supervisor::Experiment exp(cfg, "", nullptr);
  roles::TrialData last;
  ASSERT_EQ(supervisor::run_trials(cfg, exp, nullptr, &last), 23);
  EXPECT_GT(exp.trials()[21].metrics.e_rms, 10.0 * exp.trials()[0].metrics.e_rms);  // the case that matters
  EXPECT_TRUE(exp.guard_events().empty());
  const Eigen::VectorXd steps = supervisor::step_sequence_m(cfg.tuning, cfg.sample_time_s, last.samples());
  EXPECT_EQ(last.reference_m, steps);  // trial 23: the tuned PID on the step set-points
}
