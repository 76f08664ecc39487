// The LearningLaw interface and its registry: every law of the shipped configs is built
// through it, computes the hand-checked update, and continues exactly from a saved state.
#include "supervisor/learning_law.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/config.hpp"
#include "learning/lifted_model.hpp"
#include "supervisor/convergence.hpp"
#include "test_util.hpp"

using namespace iterum;

namespace {

config::ExperimentConfig shipped(const std::string& name, std::vector<std::string> sets = {}) {
  return config::load_config(test::source_dir() + "/configs/" + name + ".yaml", config::parse_overrides(sets));
}

// A trial record of cfg's length whose error is a deterministic function of the trial.
roles::TrialData record(const config::ExperimentConfig& cfg, int trial) {
  const Eigen::Index n = cfg.samples_per_trial();
  roles::TrialData d;
  d.trial = trial;
  d.applied_update_trial = trial - 1;
  d.reference_m.resize(n);
  d.position_m.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(n);
    d.reference_m[k] = 1e-3 * std::sin(6.283185307179586 * t);
    d.position_m[k] = d.reference_m[k] * (1.0 - 0.5 / trial) + 1e-6 * std::cos(17.0 * t * trial);
  }
  d.reference_offset_m = Eigen::VectorXd::Zero(n);
  d.rbf_offset_m = Eigen::VectorXd::Zero(n);
  d.feedback_V = d.feedforward_V = d.control_V = Eigen::VectorXd::Zero(n);
  return d;
}

roles::LearningUpdate next_of(supervisor::LearningLaw& law, const roles::TrialData& d, const Eigen::VectorXd& applied,
                              supervisor::LearningLaw::Outcome* outcome = nullptr) {
  roles::LearningUpdate u;
  u.apply_to_trial = d.trial + 1;
  u.based_on_trial = d.trial;
  std::string why;
  const auto o = law.update({d, applied}, u, &why);
  if (outcome) *outcome = o;
  return u;
}

void expect_same(const roles::LearningUpdate& a, const roles::LearningUpdate& b) {
  EXPECT_EQ(a.reference_offset_m, b.reference_offset_m);  // bit for bit
  EXPECT_EQ(a.feedforward_V, b.feedforward_V);
  EXPECT_EQ(a.pid_gains, b.pid_gains);
  EXPECT_EQ(a.reference_m, b.reference_m);
}

}  // namespace

TEST(LearningLawRegistry, BuildsTheLawOfEveryShippedConfig) {
  for (const char* name : {"ch3_ilc_pmlm", "ch3_rbf_ilc_pmlm", "ch4_pid_tune_lpm", "ch5_rc_delay", "ch6_pilc_none",
                           "ch3_filtered_ilc_pmlm", "ch6_gradient_ilc_none", "ch6_norm_optimal_ilc_none",
                           "ch3_model_free_ilc_pmlm"}) {
    EXPECT_NE(supervisor::make_learning_law(shipped(name)), nullptr) << name;
    EXPECT_TRUE(supervisor::law_convergence(shipped(name)).applies) << name;
  }
  // Nothing learned between trials: PID alone, or only the controller's online RBF.
  for (const char* name : {"ch2_pid_pmlm", "ch3_rbf_pmlm"}) {
    EXPECT_EQ(supervisor::make_learning_law(shipped(name)), nullptr) << name;
    EXPECT_FALSE(supervisor::law_convergence(shipped(name)).applies) << name;
  }
}

TEST(LearningLawRegistry, PTypeIlcOnTheReferenceIsEquation3_8) {
  const auto cfg = shipped("ch3_ilc_pmlm", {"experiment.sample_time_s=0.5"});  // a short trial: 13 samples
  auto law = supervisor::make_learning_law(cfg);
  roles::TrialData d = record(cfg, 1);
  const Eigen::Index n = d.samples();
  d.reference_offset_m.setLinSpaced(n, 0.0, 1e-6);
  const auto u = next_of(*law, d, Eigen::VectorXd::Zero(n));
  ASSERT_EQ(u.reference_offset_m.size(), n);
  EXPECT_EQ(u.feedforward_V.size(), 0);
  const Eigen::VectorXd e = d.error_m();
  for (Eigen::Index k = 0; k < n; ++k) {  // x_ILC,i+1(t) = x_ILC,i(t) + K e_i(t + 1), the last sample held
    EXPECT_DOUBLE_EQ(u.reference_offset_m[k], d.reference_offset_m[k] + 0.15 * e[std::min(k + 1, n - 1)]);
  }
}

TEST(LearningLawRegistry, PTypeIlcOnTheFeedforwardLearnsFromTheAppliedInput) {
  const auto cfg = shipped("ch6_pure_ilc_none");
  ASSERT_EQ(cfg.learning.target, config::LearningTarget::kFeedforward);
  auto law = supervisor::make_learning_law(cfg);
  const roles::TrialData d = record(cfg, 1);
  const Eigen::VectorXd applied = Eigen::VectorXd::Constant(d.samples(), 0.25);
  const auto u = next_of(*law, d, applied);
  ASSERT_EQ(u.feedforward_V.size(), d.samples());
  const int s = cfg.learning.shift_steps;
  EXPECT_DOUBLE_EQ(u.feedforward_V[3], 0.25 + cfg.learning.gain * d.error_m()[3 + s]);
}

TEST(LearningLawRegistry, ARejectedRecordSaysWhy) {
  const auto cfg = shipped("ch3_ilc_pmlm", {"experiment.sample_time_s=0.5"});
  auto law = supervisor::make_learning_law(cfg);
  roles::TrialData d = record(cfg, 1);
  d.position_m[2] = std::nan("");
  roles::LearningUpdate u;
  std::string why;
  EXPECT_EQ(law->update({d, Eigen::VectorXd::Zero(d.samples())}, u, &why), supervisor::LearningLaw::Outcome::kRejected);
  EXPECT_EQ(why, "non-finite samples");
}

// Save after two trials, restore into a fresh law, and both give the same third update.
void expect_continues_from_saved_state(const config::ExperimentConfig& cfg) {
  auto a = supervisor::make_learning_law(cfg);
  ASSERT_NE(a, nullptr);
  Eigen::VectorXd applied = a->initial_update().feedforward_V;
  if (applied.size() == 0) applied = Eigen::VectorXd::Zero(cfg.samples_per_trial());
  for (int trial = 1; trial <= 2; ++trial) {
    const auto u = next_of(*a, record(cfg, trial), applied);
    if (u.feedforward_V.size() > 0) applied = u.feedforward_V;
  }
  const std::vector<double> state = a->save_state();
  auto b = supervisor::make_learning_law(cfg);
  b->restore_state(state);
  EXPECT_EQ(b->save_state(), state);
  for (int trial = 3; trial <= 4; ++trial) {
    const roles::TrialData d = record(cfg, trial);
    supervisor::LearningLaw::Outcome oa{}, ob{};
    const auto ua = next_of(*a, d, applied, &oa);
    const auto ub = next_of(*b, d, applied, &ob);
    EXPECT_EQ(oa, ob);
    expect_same(ua, ub);
    if (ua.feedforward_V.size() > 0) applied = ua.feedforward_V;
  }
  std::vector<double> damaged = state;
  damaged.push_back(1.0);
  EXPECT_THROW(supervisor::make_learning_law(cfg)->restore_state(damaged), std::invalid_argument);
}

TEST(LearningLawState, RepetitiveControlContinuesFromItsPreviousPeriod) {
  expect_continues_from_saved_state(shipped("ch5_rc_delay"));
}

TEST(LearningLawState, PredictiveIlcObserverContinuesFromItsEstimate) {
  expect_continues_from_saved_state(shipped("ch6_pilc_none", {"learning.predictive.observer_gain=0.5"}));
  // Without the observer the law is memoryless: its state is empty.
  auto plain = supervisor::make_learning_law(shipped("ch6_pilc_none"));
  EXPECT_TRUE(plain->save_state().empty());
}

TEST(LearningLawState, PidTunerContinuesFromItsFitAndPhase3) {
  // Two ILC trials, then the fit: the saved state after trial 2 holds it.
  const auto cfg = shipped("ch4_pid_tune_lpm", {"experiment.trials=5", "tuning.ilc_trials=2",
                                                "experiment.sample_time_s=0.0002"});
  auto a = supervisor::make_learning_law(cfg);
  std::vector<supervisor::TrialSummary> trials(1);
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(cfg.samples_per_trial());
  for (int trial = 1; trial <= 2; ++trial) {
    const roles::TrialData d = record(cfg, trial);
    a->recorded({d, none}, trials, "");
    next_of(*a, d, none);
  }
  auto b = supervisor::make_learning_law(cfg);
  b->restore_state(a->save_state());
  EXPECT_EQ(b->save_state(), a->save_state());
  supervisor::LearningLaw::Outcome oa{}, ob{};
  const roles::TrialData d3 = record(cfg, 3);
  const auto ua = next_of(*a, d3, none, &oa), ub = next_of(*b, d3, none, &ob);
  EXPECT_EQ(oa, supervisor::LearningLaw::Outcome::kValidation);  // phase 3 prescribes, not learns
  EXPECT_EQ(ob, oa);
  expect_same(ua, ub);
  EXPECT_EQ(ua.pid_gains.size(), 3);
  EXPECT_EQ(ua.reference_m.size(), d3.samples());  // trial 4 runs PID1 on the step set-points
}

// tuning.equivalent: both: the fit's state carries the nonlinear equivalent too, and the
// fourth validation trial runs its PID with its terms as the feedforward along x_d.
TEST(LearningLawState, PidTunerWithTheNonlinearEquivalentContinuesAndPrescribesIt) {
  const auto cfg = shipped("ch4_pid_tune_lpm_nonlinear", {"experiment.trials=6", "tuning.ilc_trials=2",
                                                          "experiment.sample_time_s=0.0002"});
  auto a = supervisor::make_learning_law(cfg);
  std::vector<supervisor::TrialSummary> trials(1);
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(cfg.samples_per_trial());
  for (int trial = 1; trial <= 2; ++trial) {  // the validation trials' figures are NaN on these records
    roles::TrialData d = record(cfg, trial);
    // Δu with a Coulomb-like part, so the equivalent's fit has something to find.
    for (Eigen::Index k = 0; k < d.samples(); ++k) d.control_V[k] = 0.3 * (k < d.samples() / 2 ? 1.0 : -1.0);
    a->recorded({d, none}, trials, "");
    next_of(*a, d, none);
  }
  auto b = supervisor::make_learning_law(cfg);
  b->restore_state(a->save_state());
  EXPECT_EQ(b->save_state(), a->save_state());
  const roles::TrialData d5 = record(cfg, 5);  // the update for trial 6, the fourth validation trial
  supervisor::LearningLaw::Outcome oa{}, ob{};
  const auto ua = next_of(*a, d5, none, &oa), ub = next_of(*b, d5, none, &ob);
  EXPECT_EQ(oa, supervisor::LearningLaw::Outcome::kValidation);
  EXPECT_EQ(ob, oa);
  expect_same(ua, ub);
  EXPECT_EQ(ua.pid_gains.size(), 3);
  EXPECT_EQ(ua.reference_m.size(), 0);  // on x_d
}

// Chapter 5's RC as the tuner's learner: phase 1 is the RC's own update, the state carries
// the RC's periods and, after the fit, the delay-compensated fit.
TEST(LearningLawState, PidTunerLearnsWithTheRepetitiveController) {
  const auto cfg = shipped("ch5_rc_delay_pid_tune", {"experiment.trials=5", "tuning.ilc_trials=2"});
  auto tuner = supervisor::make_learning_law(cfg);
  auto rc = supervisor::make_learning_law(shipped("ch5_rc_delay"));
  EXPECT_EQ(tuner->initial_update().feedforward_V, rc->initial_update().feedforward_V);  // the reference
  std::vector<supervisor::TrialSummary> trials(1);
  Eigen::VectorXd applied = tuner->initial_update().feedforward_V;
  for (int trial = 1; trial <= 2; ++trial) {
    const roles::TrialData d = record(cfg, trial);
    tuner->recorded({d, applied}, trials, "");
    const auto ut = next_of(*tuner, d, applied), ur = next_of(*rc, d, applied);
    if (trial == 1) EXPECT_EQ(ut.feedforward_V, ur.feedforward_V);  // (5.3), as the RC alone
    applied = ut.feedforward_V;
  }
  auto b = supervisor::make_learning_law(cfg);
  b->restore_state(tuner->save_state());
  EXPECT_EQ(b->save_state(), tuner->save_state());
  const roles::TrialData d3 = record(cfg, 3);
  supervisor::LearningLaw::Outcome o{};
  const auto u3 = next_of(*tuner, d3, Eigen::VectorXd::Zero(d3.samples()), &o);
  EXPECT_EQ(o, supervisor::LearningLaw::Outcome::kValidation);
  EXPECT_EQ(u3.feedforward_V.size(), 0);  // the tuned PID alone: no learned input
  EXPECT_EQ(u3.pid_gains.size(), 3);
}

TEST(LearningLawState, AStatelessLawRefusesAState) {
  auto law = supervisor::make_learning_law(shipped("ch3_ilc_pmlm"));
  EXPECT_TRUE(law->save_state().empty());
  EXPECT_THROW(law->restore_state({1.0}), std::invalid_argument);
}

TEST(LearningLawRegistry, NormOptimalIlcIsMonotonicOnTheExactModelAndRunsOnAMotorLoop) {
  const auto cfg = shipped("ch6_norm_optimal_ilc_none");
  const auto r = supervisor::law_convergence(cfg);
  EXPECT_EQ(r.verdict, supervisor::Verdict::kMonotonic);
  EXPECT_LT(r.monotonic_factor, 1.0);
  // s > 0: still monotonic on the exact model (r / (q|G|^2 + r + s)), with the bias warned of.
  const auto biased = supervisor::law_convergence(shipped("ch6_norm_optimal_ilc_none", {"learning.norm_optimal.s_weight=0.1"}));
  EXPECT_EQ(biased.verdict, supervisor::Verdict::kMonotonic);
  EXPECT_LT(biased.monotonic_factor, r.monotonic_factor);
  EXPECT_FALSE(biased.warnings.empty());

  // On a feedback loop's reference (the flexible drive under its PD): the law runs on a
  // realisation of the loop's linear part, and its first update is the dense lifted solve
  // (q G'G + r I) du = q G'e with G the loop's own impulse response, to 1e-9.
  const auto loop = shipped("flex_norm_optimal_ilc");
  EXPECT_EQ(supervisor::law_convergence(loop).verdict, supervisor::Verdict::kMonotonic);
  auto law = supervisor::make_learning_law(loop);
  const roles::TrialData d = record(loop, 1);
  const auto u = next_of(*law, d, Eigen::VectorXd::Zero(d.samples()));
  Eigen::VectorXd g;
  ASSERT_TRUE(supervisor::learned_response(loop, g));
  const int rd = iterum::learning::relative_degree_of(g);
  const Eigen::Index len = d.samples() - rd;
  // The window needs g[rd .. rd + len - 1], one sample past the measured response (it starts
  // at the offset's sample): that last one from the realisation (itself checked against g).
  const auto real = iterum::learning::realise_markov(g);
  ASSERT_TRUE(real.ok) << real.why;
  Eigen::VectorXd gx(len + rd);
  Eigen::VectorXd x = real.B;
  gx[0] = 0.0;
  for (Eigen::Index k = 1; k < gx.size(); ++k, x = real.A * x) gx[k] = k < g.size() ? g[k] : real.C.dot(x);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(len, len);
  for (Eigen::Index i = 0; i < len; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) G(i, j) = gx[i - j + rd];
  }
  const double q = loop.learning.norm_optimal.q_weight, rw = loop.learning.norm_optimal.r_weight;
  const Eigen::VectorXd e = d.error_m().segment(rd, len);
  const Eigen::MatrixXd H = q * G.transpose() * G + rw * Eigen::MatrixXd::Identity(len, len);
  const Eigen::VectorXd du = H.ldlt().solve(q * G.transpose() * e);
  ASSERT_EQ(u.reference_offset_m.size(), d.samples());
  EXPECT_LT((u.reference_offset_m.head(len) - du).norm(), 1e-9 * du.norm());
}
