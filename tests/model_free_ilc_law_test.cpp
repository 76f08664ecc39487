// The model-free ILC law: its three-trial cycle (learning trial, two probes, the update),
// which trials the learning guard judges, its saved state, the probes checked against the
// plant's limits by the Experiment, trials.csv's rollout column, and what the config refuses.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/config.hpp"
#include "supervisor/experiment.hpp"
#include "supervisor/inprocess.hpp"
#include "supervisor/learning_law.hpp"
#include "supervisor/plots.hpp"
#include "supervisor/run_reader.hpp"
#include "test_util.hpp"

using namespace iterum;
using Outcome = supervisor::LearningLaw::Outcome;

namespace {

config::ExperimentConfig model_free(std::vector<std::string> sets = {}) {
  return config::load_config(test::source_dir() + "/configs/ch3_model_free_ilc_pmlm.yaml", config::parse_overrides(sets));
}

// A record of trial `trial` that ran the offset `offset`; its output a function of both.
roles::TrialData record(const config::ExperimentConfig& cfg, int trial, const Eigen::VectorXd& offset) {
  const Eigen::Index n = cfg.samples_per_trial();
  roles::TrialData d;
  d.trial = trial;
  d.applied_update_trial = trial - 1;
  d.reference_m.resize(n);
  d.position_m.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(n);
    d.reference_m[k] = 1e-3 * std::sin(6.283185307179586 * t);
    d.position_m[k] = 0.9 * d.reference_m[k] + 0.8 * offset[k] + 1e-6 * std::cos(17.0 * t);
  }
  d.reference_offset_m = offset;
  d.rbf_offset_m = Eigen::VectorXd::Zero(n);
  d.feedback_V = d.feedforward_V = d.control_V = Eigen::VectorXd::Zero(n);
  return d;
}

Outcome step(supervisor::LearningLaw& law, const roles::TrialData& d, roles::LearningUpdate& u) {
  u = {};
  u.apply_to_trial = d.trial + 1;
  u.based_on_trial = d.trial;
  std::string why;
  return law.update({d, Eigen::VectorXd::Zero(d.samples())}, u, &why);
}

}  // namespace

TEST(ModelFreeIlcLaw, RunsALearningTrialTwoProbesThenTheUpdate) {
  const auto cfg = model_free({"experiment.sample_time_s=0.05"});  // 121 samples
  const double alpha = cfg.learning.model_free.alpha, beta = cfg.learning.model_free.beta;
  auto law = supervisor::make_learning_law(cfg);
  ASSERT_NE(law, nullptr);
  const Eigen::Index n = cfg.samples_per_trial();
  Eigen::VectorXd a(n);
  for (Eigen::Index k = 0; k < n; ++k) a[k] = 1e-6 * std::sin(0.1 * static_cast<double>(k));
  const auto d1 = record(cfg, 1, a);
  roles::LearningUpdate probe_mean, probe_perturbed, next;
  EXPECT_EQ(step(*law, d1, probe_mean), Outcome::kProbe);
  EXPECT_EQ(probe_mean.reference_offset_m, Eigen::VectorXd::Constant(n, a.mean()));
  const auto d2 = record(cfg, 2, probe_mean.reference_offset_m);
  EXPECT_EQ(step(*law, d2, probe_perturbed), Outcome::kProbe);
  const Eigen::VectorXd expected_probe = (a.mean() + alpha * d1.error_m().reverse().array()).matrix();
  EXPECT_LT((probe_perturbed.reference_offset_m - expected_probe).cwiseAbs().maxCoeff(), 1e-18);
  const auto d3 = record(cfg, 3, probe_perturbed.reference_offset_m);
  EXPECT_EQ(step(*law, d3, next), Outcome::kLearned);
  // The record's map is y = 0.9 r + 0.8 a (+ a constant): H = 0.8 I, so a + 0.8 beta e_1.
  const Eigen::VectorXd gradient = a + 0.8 * beta * d1.error_m();
  EXPECT_LT((next.reference_offset_m - gradient).cwiseAbs().maxCoeff(), 1e-15);
  // Trial roles by number; the guard judges the learning trials only.
  const char* roles[] = {"learn", "probe_mean", "probe_perturbed", "learn"};
  for (int t = 1; t <= 4; ++t) {
    EXPECT_STREQ(law->rollout(t), roles[t - 1]) << t;
    EXPECT_EQ(law->judged_by_guard(t), t % 3 == 1) << t;
  }
}

TEST(ModelFreeIlcLaw, ContinuesFromItsSavedStateInEveryPhase) {
  const auto cfg = model_free({"experiment.sample_time_s=0.05"});
  const Eigen::Index n = cfg.samples_per_trial();
  for (int saved_after = 1; saved_after <= 3; ++saved_after) {
    auto a = supervisor::make_learning_law(cfg);
    Eigen::VectorXd applied = Eigen::VectorXd::Zero(n);
    roles::LearningUpdate u;
    for (int t = 1; t <= saved_after; ++t) {
      step(*a, record(cfg, t, applied), u);
      applied = u.reference_offset_m;
    }
    auto b = supervisor::make_learning_law(cfg);
    b->restore_state(a->save_state());
    EXPECT_EQ(b->save_state(), a->save_state());
    for (int t = saved_after + 1; t <= saved_after + 3; ++t) {
      roles::LearningUpdate ua, ub;
      const auto d = record(cfg, t, applied);
      EXPECT_EQ(step(*a, d, ua), step(*b, d, ub)) << saved_after << " " << t;
      EXPECT_EQ(ua.reference_offset_m, ub.reference_offset_m);  // bit for bit
      applied = ua.reference_offset_m;
    }
    std::vector<double> damaged = a->save_state();
    damaged.pop_back();
    EXPECT_THROW(supervisor::make_learning_law(cfg)->restore_state(damaged), std::invalid_argument);
  }
}

TEST(ModelFreeIlcLaw, RefusesAProbeTrialThatDidNotRunItsProbe) {
  const auto cfg = model_free({"experiment.sample_time_s=0.05"});
  auto law = supervisor::make_learning_law(cfg);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(cfg.samples_per_trial());
  roles::LearningUpdate u;
  ASSERT_EQ(step(*law, record(cfg, 1, zero), u), Outcome::kProbe);
  auto d2 = record(cfg, 2, zero);
  d2.applied_update_trial = 0;  // it ran the initial update again
  std::string why;
  EXPECT_EQ(law->update({d2, zero}, u, &why), Outcome::kRejected);
  EXPECT_NE(why.find("probe"), std::string::npos) << why;
}

TEST(ModelFreeIlcLaw, AProbeBeyondTheEndStopsStopsLearningAndTrialsCsvSaysSo) {
  // alpha = 1e5: the perturbed probe a_hat + alpha T e_1 reaches metres, past the end stops.
  const auto cfg = model_free({"experiment.trials=7", "learning.model_free.alpha=1e5"});
  const std::string dir = test::scratch_dir("model-free-probe");
  std::filesystem::remove_all(dir);
  {
    supervisor::Experiment exp(cfg, dir, nullptr);
    ASSERT_EQ(supervisor::run_trials(cfg, exp), 7);
    ASSERT_EQ(exp.guard_events().size(), 1u);
    EXPECT_EQ(exp.guard_events()[0].trial, 2);  // the mean probe's trial learned the perturbed probe
    EXPECT_NE(exp.guard_events()[0].reason.find("probe rollout refused"), std::string::npos);
    const auto& t = exp.trials();
    EXPECT_EQ(t[0].rollout, "learn");
    EXPECT_EQ(t[1].rollout, "probe_mean");
    for (std::size_t i = 2; i < t.size(); ++i) {
      EXPECT_EQ(t[i].rollout, "held") << i;
      EXPECT_EQ(t[i].limits.end_stop, 0) << i;  // the plant never ran the refused probe
    }
  }
  const std::string csv = test::read_text(dir + "/trials.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "trial,e_max_um,e_rms_um,lag_trials,held_actuations,saturated,end_stop,rollout");
  EXPECT_NE(csv.find(",learn\n2,"), std::string::npos);
  // The report reads the column; its convergence plot leaves the probe rollouts out.
  const supervisor::RunData run = supervisor::read_run(dir);
  ASSERT_TRUE(run.has_rollouts);
  ASSERT_EQ(run.trials.size(), 7u);
  EXPECT_EQ(run.trials[1].rollout, "probe_mean");
  EXPECT_EQ(run.trials[6].rollout, "held");
  const supervisor::FigurePlan plan = supervisor::plan_figures(run);
  ASSERT_FALSE(plan.figures.empty());
  const supervisor::Figure& convergence = plan.figures.front();
  EXPECT_EQ(convergence.name, "convergence");
  EXPECT_EQ(convergence.data.rfind("$learning << EOD\n1,", 0), 0u) << convergence.data;
  EXPECT_EQ(convergence.data.find("\n2,"), std::string::npos) << convergence.data;  // trial 2: a probe
  EXPECT_NE(convergence.data.find("\n3,"), std::string::npos) << convergence.data;  // trial 3: held
  EXPECT_EQ(supervisor::gnuplot_script(plan.figures).find("$learning << EOD"),
            supervisor::gnuplot_script(plan.figures).find("$learning"));  // at the top, before any use
  std::filesystem::remove_all(dir);
}

TEST(ModelFreeIlcLaw, TheConfigNeedsOnePlusThreeKTrialsAndLockstep) {
  try {
    model_free({"experiment.trials=20"});
    FAIL() << "20 trials accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("experiment.trials must be 1 + 3 k"), std::string::npos) << e.what();
  }
  try {
    model_free({"experiment.timing=realtime"});
    FAIL() << "realtime accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("experiment.timing: lockstep"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(model_free({"experiment.trials=4"}));
}
