// Chapter 2 as shipped in configs/, through the role objects the nodes use: the ripple
// identification of section 2.3 and the adaptive feedforward of section 2.5.
#include <gtest/gtest.h>

#include "core/config.hpp"
#include "supervisor/inprocess.hpp"
#include "test_util.hpp"

using namespace iterum;

namespace {
struct Outcome {
  supervisor::TrialSummary trial;
  roles::TrialData record;
};
Outcome run(const std::string& name) {
  const auto cfg = config::load_config(test::source_dir() + "/configs/" + name + ".yaml");
  supervisor::Experiment exp(cfg, "", nullptr);
  Outcome o;
  supervisor::run_trials(cfg, exp, nullptr, &o.record);
  o.trial = exp.trials().back();
  return o;
}
constexpr double kA = 130.0 * 123.0 / (16.8 * 5.4), kB = 130.0 / (16.8 * 5.4), kA1 = 8.0 / 5.4;
}  // namespace

TEST(Section2_5, AdaptiveFeedforwardCutsTheErrorByTwoOrdersAndFindsTheModel) {
  const auto pid = run("ch2_pid_pmlm").trial.metrics;
  const auto rls = run("ch2_rls_pmlm");
  // "order of 10^-2 reduction in error"
  EXPECT_LT(rls.trial.metrics.e_max, 0.02 * pid.e_max) << pid.e_max << " -> " << rls.trial.metrics.e_max;
  EXPECT_LT(rls.trial.metrics.e_rms, 0.02 * pid.e_rms) << pid.e_rms << " -> " << rls.trial.metrics.e_rms;
  // Figure 2.11: a = 176.259, b = 1.433, A1 = 1.481, A2 = 0 (ours within 0.5 % after one move)
  const Eigen::VectorXd& th = rls.trial.final_estimates;
  ASSERT_EQ(th.size(), 4);
  EXPECT_NEAR(th[0], kA, 0.005 * kA);
  EXPECT_NEAR(th[1], kB, 0.005 * kB);
  EXPECT_NEAR(th[2], kA1, 0.005 * kA1);
  EXPECT_NEAR(th[3], 0.0, 0.005 * kA1);
  // The estimates are recorded for every sample, starting from theta(0) = [0 1 0 0].
  EXPECT_EQ(rls.record.estimates.rows(), rls.record.samples());
  EXPECT_EQ(rls.record.estimates(0, 1), 1.0);
}

TEST(Section2_5, RobustCaseStillReducesTheErrorByAnOrder) {
  const auto pid = run("ch2_pid_pmlm").trial.metrics;
  const auto rob = run("ch2_rls_pmlm_robust").trial;
  // "order of 10^-1 reduction": full electrical model, noise, (2.30), 0.015 /mm assumed
  EXPECT_LT(rob.metrics.e_max, 0.1 * pid.e_max) << pid.e_max << " -> " << rob.metrics.e_max;
  EXPECT_LT(rob.metrics.e_rms, 0.1 * pid.e_rms) << pid.e_rms << " -> " << rob.metrics.e_rms;
  // The estimates do not approach a, b, A1 here (REPRODUCTION.md): only their ratio a/b,
  // the back EMF K_e, which sets the velocity feedforward, stays right.
  const Eigen::VectorXd& th = rob.final_estimates;
  ASSERT_EQ(th.size(), 4);
  EXPECT_NEAR(th[0] / th[1], kA / kB, 0.02 * kA / kB);
}
