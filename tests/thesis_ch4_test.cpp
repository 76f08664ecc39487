// Chapter 4 as shipped: PID auto-tuning through ILC on the LPM, phases 1 and 2, through
// the role objects the nodes use.
#include <gtest/gtest.h>

#include "components/config.hpp"
#include "supervisor/inprocess.hpp"
#include "supervisor/tuning.hpp"
#include "test_util.hpp"

using namespace iterum;

TEST(Section4_3, IlcPhaseAndLeastSquaresPid2) {
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch4_pid_tune_lpm.yaml");
  supervisor::Experiment exp(cfg, "", nullptr);
  roles::TrialData last;
  ASSERT_EQ(supervisor::run_trials(cfg, exp, nullptr, &last), 20);
  const auto& t = exp.trials();
  // PID1 alone: 12.9 um (the amplitude, 42.5 mm, was chosen to give it: a check of the set-up).
  EXPECT_NEAR(t[0].metrics.e_rms, 12.9, 0.05 * 12.9);
  // ILC trial 20: thesis 0.82 um.
  EXPECT_NEAR(t[19].metrics.e_rms, 0.82, 0.2 * 0.82);
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_LT(t[i].metrics.e_rms, t[i - 1].metrics.e_rms);
  // Phase 2: Kp2 within 5 % of the thesis' 0.7436 (Ki2, Kd2 differ: REPRODUCTION.md).
  const auto tuning = supervisor::tune_pid(cfg, last);
  ASSERT_EQ(tuning.fit.status, learning::PidFitStatus::kOk);
  EXPECT_NEAR(tuning.fit.pid2.kp_V_per_um, 0.7436, 0.05 * 0.7436);
}
