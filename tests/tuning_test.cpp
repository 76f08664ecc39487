// supervisor/tuning.hpp: phase 3's step figures read from a trial on the step sequence, against
// the closed-form response of a second-order loop (rise, settling, overshoot worked out from
// the formula by root finding, independently of the sampled algorithm), and what
// pid_tuning.json and the console line say.
#include "supervisor/tuning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "test_util.hpp"

namespace iterum {
namespace {

// Unit step response of wn^2 / (s^2 + 2 zeta wn s + wn^2), 0 < zeta < 1.
struct SecondOrder {
  double zeta, wn;
  double wd() const { return wn * std::sqrt(1.0 - zeta * zeta); }
  double operator()(double t) const {
    const double s = zeta / std::sqrt(1.0 - zeta * zeta);
    return 1.0 - std::exp(-zeta * wn * t) * (std::cos(wd() * t) + s * std::sin(wd() * t));
  }
};

// The root of f in [a, b] (f(a), f(b) of opposite signs), by bisection to 1e-13.
double root(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200 && b - a > 1e-13; ++i) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm > 0) == (fa > 0)) {
      a = m, fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

// The hand-worked figures of a second-order step: the 10 % and 90 % crossings lie before the
// first peak (t_p = pi / wd), where the response rises monotonically; the overshoot is
// exp(-pi zeta / sqrt(1 - zeta^2)); the 2 % settling time is the last time |y - 1| = 0.02,
// found between the extrema (t = k t_p) of the last lobe that leaves the band.
struct Expected {
  double rise_s, settling_s, overshoot_percent;
};
Expected expected(const SecondOrder& g) {
  const double tp = M_PI / g.wd();
  Expected e{};
  e.rise_s = root([&](double t) { return g(t) - 0.9; }, 0.0, tp) - root([&](double t) { return g(t) - 0.1; }, 0.0, tp);
  e.overshoot_percent = 100.0 * std::exp(-M_PI * g.zeta / std::sqrt(1.0 - g.zeta * g.zeta));
  int k = 1;  // the extremum at k t_p is |y - 1| = exp(-zeta wn k t_p)
  while (std::exp(-g.zeta * g.wn * (k + 1) * tp) > 0.02) ++k;
  const double edge = k % 2 == 1 ? 1.02 : 0.98;  // odd k: a peak above 1
  e.settling_s = root([&](double t) { return g(t) - edge; }, k * tp, (k + 1) * tp);
  return e;
}

config::TuningConfig steps() {
  config::TuningConfig t;
  t.steps_m = {0.0, 0.010, 0.030, 0.015};  // up, up, down
  t.step_hold_s = 0.05;
  return t;
}

// A trial on the step sequence whose output is the second-order loop's response to each
// set-point step: sample `from` (the first with the new set point) is the step instant.
roles::TrialData trial_with(const config::TuningConfig& t, double h, const SecondOrder& g) {
  roles::TrialData d;
  const auto hold = static_cast<Eigen::Index>(std::lround(t.step_hold_s / h));
  const Eigen::Index n = hold * static_cast<Eigen::Index>(t.steps_m.size());
  d.reference_m = supervisor::step_sequence_m(t, h, n);
  d.position_m.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index i = k / hold;
    const double from = i == 0 ? t.steps_m[0] : t.steps_m[static_cast<std::size_t>(i) - 1];
    const double to = t.steps_m[static_cast<std::size_t>(i)];
    d.position_m[k] = from + (to - from) * g(static_cast<double>(k - i * hold) * h);
  }
  return d;
}

TEST(Tuning, StepSequenceHoldsEachSetPoint) {
  const auto t = steps();
  const Eigen::VectorXd r = supervisor::step_sequence_m(t, 1e-3, 200);
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(r[49], 0.0);
  EXPECT_EQ(r[50], 0.010);
  EXPECT_EQ(r[150], 0.015);
  EXPECT_EQ(r[199], 0.015);
}

TEST(Tuning, StepFiguresOfASecondOrderLoopAreTheClosedFormOnes) {
  const double h = 1e-5;
  for (const SecondOrder g : {SecondOrder{0.5, 600.0}, SecondOrder{0.25, 900.0}}) {
    const auto t = steps();
    const Expected e = expected(g);
    const auto figures = supervisor::step_metrics(t, h, trial_with(t, h, g));
    ASSERT_EQ(figures.size(), 3u);  // one per step after the first set point
    for (const auto& m : figures) {
      ASSERT_EQ(m.status, learning::StepMetricsStatus::kOk);
      ASSERT_TRUE(m.rose && m.settled);
      // Linear interpolation between samples: errors of order h^2 y'' / y', far below h.
      EXPECT_NEAR(m.rise_time_s, e.rise_s, 0.01 * h) << "zeta " << g.zeta;
      EXPECT_NEAR(m.settling_time_s, e.settling_s, 0.01 * h) << "zeta " << g.zeta;
      // The sampled peak is within (wd h)^2 of the true one.
      EXPECT_NEAR(m.overshoot_percent, e.overshoot_percent, 100.0 * std::pow(g.wd() * h, 2)) << "zeta " << g.zeta;
    }
  }
  // The textbook figures for zeta = 0.5 (overshoot 16.3 %; settling about 4 / (zeta wn)).
  const Expected half = expected({0.5, 1.0});
  EXPECT_NEAR(half.overshoot_percent, 16.303, 1e-3);
  EXPECT_NEAR(half.rise_s, 1.64, 0.01);
  EXPECT_GT(half.settling_s, 6.0);
  EXPECT_LT(half.settling_s, 9.0);
}

TEST(Tuning, JsonAndLineSayWhatWasMeasured) {
  supervisor::PidTuning t;
  t.pid1 = {0.045, 0.03, 0.0002};
  t.fit.status = learning::PidFitStatus::kOk;
  t.fit.pid2 = {0.7, 0.5, 0.003};
  t.final_pid = learning::combine_pid1_pid2(t.pid1, t.fit.pid2);
  ASSERT_TRUE(t.usable());
  const std::string dir = test::scratch_dir("tuning");
  std::system(("mkdir -p " + dir).c_str());
  const std::string phase2 = supervisor::write_tuning(dir, t);
  EXPECT_NE(phase2.find("PID2 = (0.7000, 0.5000, 0.00300)"), std::string::npos) << phase2;
  EXPECT_NE(phase2.find("final PID = (0.7450, 0.5300, 0.00320)"), std::string::npos) << phase2;
  EXPECT_NE(phase2.find(": usable"), std::string::npos) << phase2;

  const double h = 1e-5;
  const auto steps_cfg = steps();
  supervisor::Phase3 p3;
  p3.pid1_e_rms_um = 12.9;
  p3.tuned_e_rms_um = 0.8;
  p3.pid1_steps = supervisor::step_metrics(steps_cfg, h, trial_with(steps_cfg, h, {0.25, 600.0}));
  p3.tuned_steps = supervisor::step_metrics(steps_cfg, h, trial_with(steps_cfg, h, {0.5, 900.0}));
  p3.tuned_steps[1].rose = false;  // a step that never reached 90 %: null, and left out of the mean
  const std::string phase3 = supervisor::write_tuning(dir, t, &p3);
  EXPECT_NE(phase3.find("PID1 -> the final PID"), std::string::npos) << phase3;
  EXPECT_NE(phase3.find("(2 of 3)"), std::string::npos) << phase3;
  std::ifstream in(dir + "/pid_tuning.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["final_usable"].get<bool>());
  EXPECT_TRUE(j["steps"]["tuned"][1]["rise_time_s"].is_null());
  EXPECT_NEAR(j["steps"]["tuned"][0]["rise_time_s"].get<double>(), expected({0.5, 900.0}).rise_s, 0.01 * h);
  std::system(("rm -rf " + dir).c_str());

  t.final_pid = learning::combine_pid1_pid2(t.pid1, {0.7, 0.5, -0.002});
  EXPECT_NE(supervisor::write_tuning("", t).find("not usable"), std::string::npos);
}

TEST(Tuning, JsonAndLinesHaveTheNonlinearEquivalentAndTheDelayCompensatedFit) {
  supervisor::PidTuning t;
  t.pid1 = {0.045, 0.03, 0.0002};
  t.fit.status = learning::PidFitStatus::kOk;
  t.fit.pid2 = {0.7, 0.5, -0.003};
  t.fit.residual_rms_V = 0.2;
  t.final_pid = learning::combine_pid1_pid2(t.pid1, t.fit.pid2);
  supervisor::NonlinearTuning nl;
  nl.terms.ripple_harmonics = 1;
  nl.terms.ripple_period_m = 0.0712;
  nl.fit.status = learning::PidFitStatus::kOk;
  nl.fit.pid2 = {0.7, 0.25, 0.003};
  nl.fit.coefficients_V = Eigen::Vector3d(0.37, 0.3, 0.4);
  nl.fit.residual_rms_V = 0.05;
  nl.fit.filtered_delta_u_rms_V = 2.0;
  nl.final_pid = learning::combine_pid1_pid2(t.pid1, nl.fit.pid2);
  t.nonlinear = nl;
  learning::PidFitResult shifted;
  shifted.status = learning::PidFitStatus::kOk;
  shifted.residual_rms_V = 0.01;
  shifted.filtered_delta_u_rms_V = 2.0;
  t.delay_compensated_fit = shifted;
  t.delay_samples = 200;
  const std::string phase2 = supervisor::write_tuning("", t);
  EXPECT_NE(phase2.find("not usable (a negative gain)"), std::string::npos) << phase2;  // the linear one
  EXPECT_NE(phase2.find("nonlinear equivalent: PID2 = (0.7, 0.25, 0.003), Coulomb 0.37 V, ripple 0.5 V"),
            std::string::npos) << phase2;  // |0.3 + 0.4i|
  EXPECT_NE(phase2.find("residual 0.05 of 2 V rms (linear 0.2): usable"), std::string::npos) << phase2;
  EXPECT_NE(phase2.find("with the 200-sample delay compensated"), std::string::npos) << phase2;

  const std::string dir = test::scratch_dir("tuning_nl");
  std::system(("mkdir -p " + dir).c_str());
  supervisor::Phase3 p3;
  p3.pid1_e_rms_um = 12.9;
  p3.tuned_e_rms_um = 12.9;
  p3.learner_e_rms_um = 0.8;
  EXPECT_NE(supervisor::write_tuning(dir, t, &p3).find("PID tuner, phase 3"), std::string::npos);
  p3.nonlinear_e_rms_um = 0.5;
  const std::string last = supervisor::write_tuning(dir, t, &p3);
  EXPECT_NE(last.find("alone on x_d e_rms 0.500 um; the learner's last trial 0.800 um, the linear PID alone 12.900 um"),
            std::string::npos) << last;
  std::ifstream in(dir + "/pid_tuning.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(j["on_reference"]["learner_last_trial_e_rms_um"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(j["on_reference"]["nonlinear_e_rms_um"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["nonlinear_equivalent"]["coulomb_V"].get<double>(), 0.37);
  EXPECT_DOUBLE_EQ(j["nonlinear_equivalent"]["ripple_cos_V"][0].get<double>(), 0.4);
  EXPECT_TRUE(j["nonlinear_equivalent"]["final_usable"].get<bool>());
  EXPECT_DOUBLE_EQ(j["nonlinear_equivalent"]["final"]["ki_V_per_um_s"].get<double>(), 0.28);
  EXPECT_EQ(j["delay_compensated_fit"]["delay_samples"].get<int>(), 200);
  EXPECT_DOUBLE_EQ(j["delay_compensated_fit"]["residual_rms_V"].get<double>(), 0.01);
  std::system(("rm -rf " + dir).c_str());
}

// The tuner's Δu is the learned part of the control: for chapter 5's RC (no PID1) the
// learned feedforward itself; the record's fixed feedforward is left out either way.
TEST(Tuning, DeltaUIsTheLearnedPartOfTheControl) {
  auto cfg = config::load_config(test::source_dir() + "/configs/ch5_rc_delay_pid_tune.yaml");
  const Eigen::Index n = cfg.samples_per_trial();
  roles::TrialData d;
  d.reference_m = Eigen::VectorXd::Zero(n);
  d.position_m.resize(n);
  Eigen::VectorXd learned(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * cfg.sample_time_s;
    d.position_m[k] = -1e-6 * std::sin(1.3 * t) - 1e-6 * std::cos(0.4 * t);  // e = -x, in "um" of the unit
    learned[k] = 2e-6 * (-d.position_m[k] * 1e6);                                // a pure P of e: kp = 2e-6 per micro-unit
  }
  d.feedforward_V = learned.array() + 0.25;  // 0.25: a fixed feedforward of the controller's own
  d.control_V = d.feedforward_V;             // no PID1
  const auto t = supervisor::tune_pid(cfg, d, learned);
  ASSERT_EQ(t.fit.status, learning::PidFitStatus::kOk);
  EXPECT_NEAR(t.fit.pid2.kp_V_per_um, 2e-6, 1e-12);
  EXPECT_NEAR(t.fit.pid2.ki_V_per_um_s, 0.0, 1e-12);
  ASSERT_TRUE(t.delay_compensated_fit.has_value());
  EXPECT_EQ(t.delay_samples, 200);  // the RC's assumed 2 s at 10 ms
  // e(k + 200) is not a P of e(k): the shifted fit explains less of this Δu.
  EXPECT_GT(t.delay_compensated_fit->residual_rms_V, 10.0 * t.fit.residual_rms_V);
}

}  // namespace
}  // namespace iterum
