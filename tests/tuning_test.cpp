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

}  // namespace
}  // namespace iterum
