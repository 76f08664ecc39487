// Chapter 5 as shipped in configs/: repetitive control of the time-delay plant (5.40),
// through the role objects the nodes use, and the convergence check run before a run.
#include <gtest/gtest.h>

#include "core/config.hpp"
#include "supervisor/convergence.hpp"
#include "supervisor/inprocess.hpp"
#include "test_util.hpp"

using namespace iterum;

namespace {
config::ExperimentConfig shipped(const std::string& name) {
  return config::load_config(test::source_dir() + "/configs/" + name + ".yaml");
}
std::vector<supervisor::TrialSummary> run(const std::string& name) {
  const auto cfg = shipped(name);
  supervisor::Experiment exp(cfg, "", nullptr);
  supervisor::run_trials(cfg, exp);
  return exp.trials();
}
}  // namespace

TEST(Section5_4, NewRcWithExactDelayConverges) {
  const auto t = run("ch5_rc_delay");
  ASSERT_EQ(t.size(), 30u);
  EXPECT_NEAR(t[0].metrics.e_max, 1.83, 0.15 * 1.83);  // thesis cycle 1: 1.83 / 1.05
  EXPECT_NEAR(t[0].metrics.e_rms, 1.05, 0.15 * 1.05);
  EXPECT_NEAR(t[29].metrics.e_max, 0.021, 0.15 * 0.021);  // thesis cycle 30: 0.021 / 0.014
  EXPECT_NEAR(t[29].metrics.e_rms, 0.014, 0.15 * 0.014);
}

TEST(Section5_4, NewRcWithFortyPercentDelayErrorAndNoiseStillConverges) {
  const auto t = run("ch5_rc_delay_robust");
  EXPECT_LT(t[29].metrics.e_rms, 0.1 * t[0].metrics.e_rms);
  EXPECT_NEAR(t[29].metrics.e_max, 0.155, 0.15 * 0.155);  // thesis: about 0.155 / 0.054
  EXPECT_NEAR(t[29].metrics.e_rms, 0.054, 0.15 * 0.054);
}

TEST(Section5_4, UsualRcDiverges) {
  const auto t = run("ch5_rc_usual_delay");
  for (std::size_t i = 2; i < t.size(); ++i) EXPECT_GT(t[i].metrics.e_rms, t[i - 1].metrics.e_rms) << "cycle " << i + 1;
  EXPECT_GT(t.back().metrics.e_rms, 2.0 * t.front().metrics.e_rms);
}

TEST(Section5_4, ConvergenceCheckSeparatesTheThreeCases) {
  const auto exact = supervisor::check_convergence(shipped("ch5_rc_delay"));
  const auto robust = supervisor::check_convergence(shipped("ch5_rc_delay_robust"));
  const auto usual = supervisor::check_convergence(shipped("ch5_rc_usual_delay"));
  ASSERT_TRUE(exact.applies && robust.applies && usual.applies);
  EXPECT_TRUE(exact.converges);
  EXPECT_TRUE(robust.converges);
  EXPECT_FALSE(usual.converges);
  // Theorem 5.1's lifted figure with the delay shift: 1 - 0.4 * CG, CG = g[N + 1] = 0.0012091
  EXPECT_NEAR(exact.figures[0].value, 1 - 0.4 * 0.0012091, 1e-6);
  // At the reference frequency: 0.729 (exact), 0.745 (2.8 s assumed), 1.038 (usual: grows)
  EXPECT_NEAR(exact.figures[1].value, 0.729, 0.002);
  EXPECT_NEAR(robust.figures[1].value, 0.745, 0.002);
  EXPECT_NEAR(usual.figures[1].value, 1.038, 0.002);
  EXPECT_FALSE(exact.warnings.empty());  // a harmonic near 7.9 rad/s grows in a long run
}

TEST(Section5_4, RepetitiveControlNeedsNoResetAndLockstep) {
  auto bad = [](const std::string& from, const std::string& to) {
    std::string text = test::read_text(test::source_dir() + "/configs/ch5_rc_delay.yaml");
    text.replace(text.find(from), from.size(), to);
    const std::string path = test::write_text(test::scratch_dir("rc") + ".yaml", text);
    try {
      config::load_config(path);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(bad("reset_between_trials: false", "reset_between_trials: true").find("learning.law"), std::string::npos);
  EXPECT_NE(bad("timing: lockstep", "timing: realtime").find("lockstep"), std::string::npos);
}
