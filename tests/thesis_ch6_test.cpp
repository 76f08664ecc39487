// Chapter 6 as shipped in configs/: predictive ILC (6.20) against the pure P-type ILC on
// the injection-moulding ram (6.45), four scenarios, through the role objects the nodes use.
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
std::vector<double> e_rms(const std::string& name) {
  const auto cfg = shipped(name);
  supervisor::Experiment exp(cfg, "", nullptr);
  supervisor::run_trials(cfg, exp);
  std::vector<double> out;
  for (const auto& t : exp.trials()) out.push_back(t.metrics.e_rms);
  return out;
}
const char* kScenarios[] = {"none", "model_error", "noise", "disturbance"};
}  // namespace

TEST(Section6_4, BothLawsConvergeInEveryScenario) {
  for (const char* s : kScenarios) {
    const auto p = e_rms(std::string("ch6_pilc_") + s), q = e_rms(std::string("ch6_pure_ilc_") + s);
    ASSERT_EQ(p.size(), 20u);
    EXPECT_LT(p[19], 0.05 * p[0]) << "predictive, " << s;
    EXPECT_LT(q[19], 0.05 * q[0]) << "P-type, " << s;
    EXPECT_TRUE(supervisor::check_convergence(shipped(std::string("ch6_pilc_") + s)).converges) << s;
    EXPECT_TRUE(supervisor::check_convergence(shipped(std::string("ch6_pure_ilc_") + s)).converges) << s;
  }
}

TEST(Section6_4, PredictiveWinsLateWithoutNoise) {
  // What holds of "predictive wins": by trial 20 in the noise-free scenarios.
  for (const char* s : {"none", "model_error"}) {
    const auto p = e_rms(std::string("ch6_pilc_") + s), q = e_rms(std::string("ch6_pure_ilc_") + s);
    EXPECT_LT(p[19], q[19]) << s;
  }
}

TEST(Section6_4, PTypeIsAheadEarly_TheThesisClaimDoesNotHoldThere) {
  // Not the thesis' claim: with h = 4 the predictive gain b/a = 1/3 shrinks every frequency
  // by about 2/3 per trial (E's spectrum), while the aligned P-type removes the step's
  // low-frequency error faster (REPRODUCTION.md). Guarded so a change to either law shows.
  for (const char* s : kScenarios) {
    const auto p = e_rms(std::string("ch6_pilc_") + s), q = e_rms(std::string("ch6_pure_ilc_") + s);
    for (int i = 1; i < 10; ++i) EXPECT_LT(q[i], p[i]) << s << ", trial " << i + 1;
  }
}
