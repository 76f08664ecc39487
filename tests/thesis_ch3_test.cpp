// Section 3.4's schemes, as shipped in configs/, through the role objects the nodes use
// (run_trials: the in-process runner): the thesis' figures and trends.
#include <gtest/gtest.h>

#include <map>

#include "core/config.hpp"
#include "supervisor/convergence.hpp"
#include "supervisor/inprocess.hpp"
#include "test_util.hpp"

using namespace iterum;

namespace {
// Per-trial figures of a shipped config, simulated once per test binary.
const std::vector<supervisor::TrialSummary>& run(const std::string& name, const std::vector<std::string>& sets = {}) {
  static std::map<std::string, std::vector<supervisor::TrialSummary>> cache;
  std::string key = name;
  for (const auto& s : sets) key += " " + s;
  auto it = cache.find(key);
  if (it == cache.end()) {
    const auto cfg =
        config::load_config(test::source_dir() + "/configs/" + name + ".yaml", config::parse_overrides(sets));
    supervisor::Experiment exp(cfg, "", nullptr);
    supervisor::run_trials(cfg, exp);
    it = cache.emplace(key, exp.trials()).first;
  }
  return it->second;
}
const auto& standard() { return run("ch3_ilc_pmlm", {"experiment.trials=1"}); }
const auto& ilc_only() { return run("ch3_ilc_pmlm"); }
const auto& rbf_only() { return run("ch3_rbf_pmlm"); }
const auto& rbf_ilc() { return run("ch3_rbf_ilc_pmlm"); }
const auto& rbf_ilc_51() { return run("ch3_rbf_ilc_l51_pmlm", {"experiment.trials=48"}); }
}  // namespace

TEST(Section3_4, StandardControllerWithinTwentyPercent) {
  const auto& t = standard();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NEAR(t[0].metrics.e_max, 20.49, 0.2 * 20.49) << "thesis e_MAX = 20.49 um";
  EXPECT_NEAR(t[0].metrics.e_rms, 11.63, 0.2 * 11.63) << "thesis e_RMS = 11.63 um";
}

TEST(Section3_4_2, IlcOnlyErmsFallsEveryTrial) {
  const auto& t = ilc_only();
  ASSERT_EQ(t.size(), 20u);
  EXPECT_EQ(t[0].metrics.e_rms, standard()[0].metrics.e_rms);  // trial 1: no learning yet
  for (std::size_t i = 1; i < t.size(); ++i) {
    EXPECT_LT(t[i].metrics.e_rms, t[i - 1].metrics.e_rms) << "trial " << t[i].trial;
  }
  EXPECT_LT(t.back().metrics.e_rms, 0.2 * t.front().metrics.e_rms);
}

TEST(Section3_4_1, RbfOnlyFirstCycleWithinTwentyPercent) {
  // "e_RMS reduced to 3.2 um at a maximum error of 9.02 um after only one cycle": the
  // weights start at zero and learn while trial 1 runs.
  const auto& r = rbf_only();
  EXPECT_NEAR(r[0].metrics.e_rms, 3.2, 0.2 * 3.2);
  EXPECT_LT(r[0].metrics.e_max, 0.5 * standard()[0].metrics.e_max);  // 9.02 um reported beside it
}

TEST(Section3_4_1, RbfOnlyImprovementTapersAfterTheFifthCycle) {
  // "incremental improvement tapers and slows considerably after the 5th cycle": the
  // mean gain per trial over trials 5..20 is under a tenth of that over trials 1..5.
  const auto& r = rbf_only();
  ASSERT_EQ(r.size(), 20u);
  EXPECT_LT((r[4].metrics.e_rms - r[19].metrics.e_rms) / 15.0, 0.1 * (r[0].metrics.e_rms - r[4].metrics.e_rms) / 4.0);
  EXPECT_LT((r[4].metrics.e_max - r[19].metrics.e_max) / 15.0, 0.1 * (r[0].metrics.e_max - r[4].metrics.e_max) / 4.0);
}

TEST(Section3_4_2, IlcOnlyIsSlowerButStillImprovingAtTrialTwenty) {
  const auto& rbf = rbf_only();
  const auto& ilc = ilc_only();
  for (int i = 0; i < 20; ++i) EXPECT_LT(rbf[i].metrics.e_rms, ilc[i].metrics.e_rms) << "trial " << i + 1;
  EXPECT_LT(ilc[19].metrics.e_rms, ilc[18].metrics.e_rms);
  // "able to reduce the maximum tracking error iteratively ... fares favorably compared to
  // the RBF-only scheme where the incremental improvement after the initial few cycles is limited"
  EXPECT_LT(ilc[19].metrics.e_max, rbf[19].metrics.e_max);
}

TEST(Section3_4_3, RbfIlcKeepsTheFastStartAndBeatsBothAtTrialTwenty) {
  const auto& rbf = rbf_only();
  const auto& ilc = ilc_only();
  const auto& both = rbf_ilc();
  ASSERT_EQ(both.size(), 20u);
  EXPECT_EQ(both[0].metrics.e_rms, rbf[0].metrics.e_rms);  // trial 1: x_ILC is still zero
  EXPECT_LT(both[1].metrics.e_rms, ilc[1].metrics.e_rms);
  EXPECT_LT(both[19].metrics.e_max, rbf[19].metrics.e_max);
  EXPECT_LT(both[19].metrics.e_rms, rbf[19].metrics.e_rms);
  EXPECT_LT(both[19].metrics.e_max, ilc[19].metrics.e_max);
  EXPECT_LT(both[19].metrics.e_rms, ilc[19].metrics.e_rms);
}

TEST(Section3_4_3, HalfSizedNetworkMeetsTheFullOneWithinFortyEightCycles) {
  const auto& l101 = rbf_ilc();
  const auto& l51 = rbf_ilc_51();
  ASSERT_EQ(l51.size(), 48u);
  EXPECT_GT(l51[19].metrics.e_rms, l101[19].metrics.e_rms);  // smaller network: worse at 20
  int first = 0;
  for (int i = 0; i < 48 && first == 0; ++i) {
    if (l51[i].metrics.e_max <= l101[19].metrics.e_max && l51[i].metrics.e_rms <= l101[19].metrics.e_rms) first = i + 1;
  }
  EXPECT_GT(first, 0) << "L = 51 never met L = 101's trial-20 figures";
}

TEST(Section3_4, IlcConvergenceCheckOnTheLinearLoop) {
  // (3.8) on the sampled PD loop: g[1] ~ b (k_p + k_d / h) h^2 / 2 = 1.433 (1.5e5 + 4.8e5) 2.5e-7 / 2
  // = 0.113 (m per m of offset, the loop's first response), so |1 - K g[1]| ~ 0.983.
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml");
  const auto r = supervisor::check_convergence(cfg);
  ASSERT_TRUE(r.applies);
  EXPECT_TRUE(r.converges);
  EXPECT_NEAR(r.figures[0].value, 1 - 0.15 * 0.113, 0.001);
  EXPECT_GT(r.figures[1].value, 1.0);  // no Q-filter: not monotonic at high frequency (warned)
  EXPECT_FALSE(r.warnings.empty());
  // Theorem 3.1's matrix: C2 θ = (velocity after one sample per unit offset) K ~ 14, so its
  // sufficient condition cannot hold at section 3.4's gains (REPRODUCTION.md).
  ASSERT_EQ(r.figures.size(), 3u);
  EXPECT_GT(r.figures[2].value, 1.0);
}
