#include "learning/pid_autotuner.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "learning/metrics.hpp"
#include "learning/p_type_ilc.hpp"
#include "learning/step_metrics.hpp"
#include "plant/lpm_plant.hpp"

using iterum::learning::combine_pid1_pid2;
using iterum::learning::EstimatorFilter;
using iterum::learning::FinalPidStatus;
using iterum::learning::PidAutotuner;
using iterum::learning::PidAutotunerConfig;
using iterum::learning::PidFitResult;
using iterum::learning::PidFitStatus;
using iterum::learning::PidTheta;
using iterum::learning::RegressorForm;
using iterum::learning::step_response_metrics;
using iterum::learning::StepMetricsStatus;
using iterum::learning::StepResponseMetrics;
using iterum::learning::tracking_metrics;
using iterum::learning::TrackingMetrics;

namespace {

// A tiny sampled PID on the error in µm, with the conventions of learning/pid_controller.hpp
// (rectangular integral I_k = I_{k-1} + h e_k, backward difference, 0 on the first sample).
struct LocalPid {
  PidTheta g;
  double h;
  double integral_um_s = 0.0, previous_um = 0.0;
  bool has_previous = false;
  void reset() {
    integral_um_s = previous_um = 0.0;
    has_previous = false;
  }
  double update(double e_um) {
    integral_um_s += h * e_um;
    const double d = has_previous ? (e_um - previous_um) / h : 0.0;
    previous_um = e_um;
    has_previous = true;
    return g.kp_V_per_um * e_um + g.ki_V_per_um_s * integral_um_s + g.kd_V_s_per_um * d;
  }
};

PidAutotunerConfig config(double h, RegressorForm form = RegressorForm::kSampledPid) {
  PidAutotunerConfig c;
  c.sample_time_s = h;
  c.regressor_form = form;
  return c;
}

}  // namespace

// --- H_f of (4.16) ------------------------------------------------------------------------

TEST(EstimatorFilter, ZohOfEquation4_16IsExactForAStep) {
  // H_f = 1600/(s+40)² (ζ = 1). Unit step from rest, a = 40:
  //   y = 1 - (1 + a t) e^{-at},  ẏ = a² t e^{-at},  ∫y = t - 2/a + (2 + a t) e^{-at} / a.
  const double h = 1e-3, a = 40.0;
  EstimatorFilter f(40.0, 1.0, h);
  for (int k = 0; k < 300; ++k) {
    f.update(1.0);
    const double t = (k + 1) * h, ex = std::exp(-a * t);
    ASSERT_NEAR(f.output(), 1 - (1 + a * t) * ex, 1e-13) << k;
    ASSERT_NEAR(f.derivative(), a * a * t * ex, 1e-11) << k;
    ASSERT_NEAR(f.integral(), t - 2 / a + (2 + a * t) * ex / a, 1e-13) << k;
  }
  // The H_f block of A_d has the double eigenvalue e^{-40 h}; the integrator stays at 1.
  EXPECT_NEAR(f.a_d()(0, 0), 1.0, 1e-15);
  EXPECT_NEAR((f.a_d().bottomRightCorner<2, 2>().trace()), 2 * std::exp(-a * h), 1e-14);
  EXPECT_NEAR((f.a_d().bottomRightCorner<2, 2>().determinant()), std::exp(-2 * a * h), 1e-14);
  f.reset();
  EXPECT_EQ(f.output(), 0.0);
}

TEST(EstimatorFilter, RejectsBadParameters) {
  EXPECT_THROW(EstimatorFilter(0.0, 1.0, 1e-3), std::invalid_argument);
  EXPECT_THROW(EstimatorFilter(40.0, -1.0, 1e-3), std::invalid_argument);
  EXPECT_THROW(EstimatorFilter(40.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(EstimatorFilter(40.0, 1.0, NAN), std::invalid_argument);
}

// --- least squares (4.9)-(4.12) -------------------------------------------------------------

TEST(PidAutotuner, RecoversASampledPidExactly) {
  // Δu generated from e by a known sampled PID: the kSampledPid regression is exact.
  const double h = 1e-3;
  const int n = 4000;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  Eigen::VectorXd e(n), du(n);
  const PidTheta truth = PidTheta::section_4_3_pid2();
  LocalPid pid{truth, h};
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    e[k] = 2.0 * std::sin(1.57 * t) + 0.7 * std::cos(9.0 * t + 0.3) + noise(rng);  // µm
    du[k] = pid.update(e[k]);
  }
  const PidFitResult r = PidAutotuner(config(h)).fit(e, du);
  ASSERT_EQ(r.status, PidFitStatus::kOk);
  EXPECT_NEAR(r.pid2.kp_V_per_um, truth.kp_V_per_um, 1e-10);
  EXPECT_NEAR(r.pid2.ki_V_per_um_s, truth.ki_V_per_um_s, 1e-10);
  EXPECT_NEAR(r.pid2.kd_V_s_per_um, truth.kd_V_s_per_um, 1e-12);
  EXPECT_LT(r.residual_rms_V, 1e-11 * r.filtered_delta_u_rms_V);
  EXPECT_EQ(r.samples_used, n);
}

TEST(PidAutotuner, ContinuousFormFitsAContinuousPidToOrderH) {
  // e(t) = sin(ωt) (µm) with exact ∫ and derivative: Δu = Kp e + Ki ∫e + Kd ė (4.4),
  // sampled. The literal (4.10) form sees e as held (ZOH), so the fit is off by O(h).
  const PidTheta truth{0.7436, 0.2612, 0.0051};
  for (const double h : {1e-3, 1e-4}) {
    const int n = static_cast<int>(std::lround(4.0 / h));
    const double w = 2 * M_PI * 0.5;
    Eigen::VectorXd e(n), du(n);
    for (int k = 0; k < n; ++k) {
      const double t = k * h;
      e[k] = std::sin(w * t) + 0.3 * std::sin(5 * w * t);
      const double ie = (1 - std::cos(w * t)) / w + 0.3 * (1 - std::cos(5 * w * t)) / (5 * w);
      const double de = w * std::cos(w * t) + 1.5 * w * std::cos(5 * w * t);
      du[k] = truth.kp_V_per_um * e[k] + truth.ki_V_per_um_s * ie + truth.kd_V_s_per_um * de;
    }
    const PidFitResult r = PidAutotuner(config(h, RegressorForm::kContinuousTime)).fit(e, du);
    ASSERT_EQ(r.status, PidFitStatus::kOk);
    // Holding e over h delays it by h/2: the fit absorbs that as Kd ≈ Kd + Kp h/2, etc.
    const double tol = 2.0 * h;
    EXPECT_NEAR(r.pid2.kp_V_per_um, truth.kp_V_per_um, tol * truth.kp_V_per_um) << h;
    EXPECT_NEAR(r.pid2.ki_V_per_um_s, truth.ki_V_per_um_s, tol * truth.ki_V_per_um_s) << h;
    EXPECT_NEAR(r.pid2.kd_V_s_per_um, truth.kd_V_s_per_um, truth.kp_V_per_um * h) << h;
  }
}

TEST(PidAutotuner, WindowUsesOnlyItsSamples) {
  const double h = 1e-3;
  const int n = 3000;
  Eigen::VectorXd e(n), du(n);
  LocalPid pid{{0.1, 0.2, 0.003}, h};
  for (int k = 0; k < n; ++k) {
    e[k] = std::sin(0.003 * k * k * 1e-1) + 0.2 * std::cos(0.02 * k);
    du[k] = pid.update(e[k]);
  }
  du.tail(1000).setConstant(1e3);  // garbage after the window: no influence
  const PidAutotuner tuner(config(h));
  const PidFitResult r = tuner.fit(e, du, 500, 1500);
  ASSERT_EQ(r.status, PidFitStatus::kOk);
  EXPECT_EQ(r.samples_used, 1500);
  EXPECT_NEAR(r.pid2.kp_V_per_um, 0.1, 1e-10);
  EXPECT_NEAR(r.pid2.ki_V_per_um_s, 0.2, 1e-10);
  EXPECT_NEAR(r.pid2.kd_V_s_per_um, 0.003, 1e-12);
  EXPECT_NE(tuner.fit(e, du).pid2.kp_V_per_um, r.pid2.kp_V_per_um);
}

TEST(PidAutotuner, StatusesAndValidation) {
  const PidAutotuner tuner(config(1e-3));
  Eigen::VectorXd e = Eigen::VectorXd::LinSpaced(100, 0, 1), du = e, shorter(99);
  EXPECT_EQ(tuner.fit(e, shorter).status, PidFitStatus::kSizeMismatch);
  EXPECT_EQ(tuner.fit(e, du, 50, 51).status, PidFitStatus::kEmptyWindow);
  EXPECT_EQ(tuner.fit(e, du, -1, 10).status, PidFitStatus::kEmptyWindow);
  EXPECT_EQ(tuner.fit(e, du, 0, 0).status, PidFitStatus::kEmptyWindow);
  EXPECT_EQ(tuner.fit(Eigen::VectorXd::Zero(100), du).status, PidFitStatus::kIllConditioned);  // e ≡ 0
  e[10] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(tuner.fit(e, du).status, PidFitStatus::kNonFinite);
  EXPECT_EQ(tuner.fit(e, du, 20, 30).status, PidFitStatus::kNonFinite);  // NaN feeds the filters before the window
  EXPECT_THROW(PidAutotuner(config(0.0)), std::invalid_argument);
  PidAutotunerConfig bad = config(1e-3);
  bad.filter_natural_frequency_rad_s = -40;
  EXPECT_THROW(PidAutotuner{bad}, std::invalid_argument);
  bad = config(1e-3);
  bad.max_condition_number = 0.5;
  EXPECT_THROW(PidAutotuner{bad}, std::invalid_argument);
}

TEST(PidAutotuner, CombineIsEquation4_13) {
  const auto f = combine_pid1_pid2(PidTheta::section_4_3_pid1(), PidTheta::section_4_3_pid2());
  EXPECT_EQ(f.status, FinalPidStatus::kOk);
  const PidTheta thesis = PidTheta::section_4_3_final();  // K_p = 0.7886, K_i = 0.2912, K_d = 0.0053
  EXPECT_NEAR(f.gains.kp_V_per_um, thesis.kp_V_per_um, 1e-12);
  EXPECT_NEAR(f.gains.ki_V_per_um_s, thesis.ki_V_per_um_s, 1e-12);  // K_i1 + K_i2, not "K_i1 + K_i1"
  EXPECT_NEAR(f.gains.kd_V_s_per_um, thesis.kd_V_s_per_um, 1e-12);
  EXPECT_EQ(combine_pid1_pid2(PidTheta::section_4_3_pid1(), {0.7, 0.5, -0.002}).status, FinalPidStatus::kNegativeGain);
}

// --- step-response figures ------------------------------------------------------------------

TEST(StepMetrics, HandComputedSamples) {
  Eigen::VectorXd y(5);
  y << 0.0, 0.5, 1.2, 0.99, 1.0;  // step 0 -> 1, h = 1 s
  const StepResponseMetrics m = step_response_metrics(y, 0.0, 1.0, 1.0);
  ASSERT_EQ(m.status, StepMetricsStatus::kOk);
  EXPECT_TRUE(m.rose);
  EXPECT_TRUE(m.settled);
  EXPECT_NEAR(m.rise_time_s, (1 + 0.4 / 0.7) - 0.2, 1e-12);        // 10 % at t = 0.2, 90 % at 1.571
  EXPECT_NEAR(m.settling_time_s, 2 + 0.18 / 0.21, 1e-12);           // leaves 1.02 between k = 2 and 3
  EXPECT_NEAR(m.overshoot_percent, 20.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.e_max, 1.0);
  EXPECT_NEAR(m.e_rms, std::sqrt((1 + 0.25 + 0.04 + 1e-4) / 5), 1e-12);
  // The same step downwards (from 5 to 4) is mirrored.
  Eigen::VectorXd down = 5.0 - y.array();
  const StepResponseMetrics d = step_response_metrics(down, 5.0, 4.0, 1.0);
  EXPECT_NEAR(d.rise_time_s, m.rise_time_s, 1e-12);
  EXPECT_NEAR(d.settling_time_s, m.settling_time_s, 1e-12);
  EXPECT_NEAR(d.overshoot_percent, 20.0, 1e-12);
}

TEST(StepMetrics, FirstOrderLag) {
  // y = 1 - e^{-t/τ}: rise 10-90 % = τ ln 9, 2 % settling = τ ln 50, no overshoot.
  const double tau = 0.01, h = 1e-5;
  const int n = 10000;
  Eigen::VectorXd y(n);
  for (int k = 0; k < n; ++k) y[k] = 1 - std::exp(-k * h / tau);
  const StepResponseMetrics m = step_response_metrics(y, 0.0, 1.0, h);
  EXPECT_NEAR(m.rise_time_s, tau * std::log(9.0), 1e-7);
  EXPECT_NEAR(m.settling_time_s, tau * std::log(50.0), 1e-7);
  EXPECT_EQ(m.overshoot_percent, 0.0);
}

TEST(StepMetrics, Statuses) {
  Eigen::VectorXd y = Eigen::VectorXd::Constant(10, 0.5);
  const StepResponseMetrics never = step_response_metrics(y, 0.0, 1.0, 1e-3);
  EXPECT_EQ(never.status, StepMetricsStatus::kOk);
  EXPECT_FALSE(never.rose);
  EXPECT_FALSE(never.settled);
  EXPECT_TRUE(std::isnan(never.rise_time_s));
  EXPECT_TRUE(std::isnan(never.settling_time_s));
  EXPECT_EQ(step_response_metrics(Eigen::VectorXd(), 0, 1, 1e-3).status, StepMetricsStatus::kEmpty);
  EXPECT_EQ(step_response_metrics(y, 1.0, 1.0, 1e-3).status, StepMetricsStatus::kZeroStep);
  EXPECT_EQ(step_response_metrics(y, 0.0, 1.0, 0.0).status, StepMetricsStatus::kBadSettings);
  y[3] = NAN;
  EXPECT_EQ(step_response_metrics(y, 0.0, 1.0, 1e-3).status, StepMetricsStatus::kNonFinite);
}

// --- section 4.3 on the LPM ---------------------------------------------------------------
//
// Choices where the thesis is silent:
// * sample time 0.1 ms (10 kHz). Section 4.3 gives none (1 kHz is the experiment of 4.4).
//   The thesis' final K_d = 0.0053 V·s/µm cannot run at 1 kHz with a backward-difference
//   derivative: on the (nearly) double integrator the derivative loop's discrete poles
//   need b K_d h < 2, b = 8.1/5.4 m/(V s²) = 1.5e6 µm/(V s²), so h < 2/(1.5e6 · 0.0053)
//   = 0.25 ms (FinalPidNeedsASampleTimeBelow0_25ms below). 10 kHz is the round rate above.
// * reference x_d = A (1 - cos 2π 0.25 t): a 0.25 Hz sinusoid that starts at rest, since
//   every trial starts from rest (plant and PID reset, as in chapter 3). A sine starting at
//   full speed would give PID_1 alone e_MAX ≈ 160 µm, far from the thesis' 28.3 µm.
// * A = 42.5 mm: the amplitude at which PID_1 alone gives the thesis' e_RMS = 12.9 µm
//   (11.8 µm at 30 mm, 13.2 µm at 45 mm; the error is dominated by the 3 N Coulomb
//   friction). Peak speed 67 mm/s and stroke 85 mm are inside Table 4.1's limits.
// * noise: Gaussian, σ = 0.1 µm on the reported position (Table 4.1's resolution).
// * the ILC shift is one sample, (4.3); e and Δu as documented in pid_autotuner.hpp.
namespace {

constexpr double kH = 1e-4;
constexpr double kPeriodS = 4.0;  // 0.25 Hz
constexpr double kAmplitudeUm = 42500.0;
constexpr double kNoiseUm = 0.1;
constexpr double kLambda = 0.14;
constexpr int kTrials = 20;
constexpr int kSubsteps = 2;  // RK4 sub-steps per 0.1 ms sample (4 changes no printed digit)

int samples(double h) { return static_cast<int>(std::lround(kPeriodS / h)); }

Eigen::VectorXd reference_um(double h) {
  const int n = samples(h);
  Eigen::VectorXd xd(n);
  for (int k = 0; k < n; ++k) xd[k] = kAmplitudeUm * (1 - std::cos(2 * M_PI * k * h / kPeriodS));
  return xd;
}

iterum::plant::LpmParameters lpm(std::uint64_t seed) {
  iterum::plant::LpmParameters p;
  p.measurement_noise_std_m = kNoiseUm * 1e-6;
  p.noise_seed = seed;
  return p;
}

struct Phase1 {
  std::vector<TrackingMetrics> measured;  // e = x_d - measured x, per trial
  std::vector<TrackingMetrics> truth;     // e = x_d - true x
  Eigen::VectorXd e_um, delta_u_V, u_V;   // of the last trial
};

// Figure 4.2: PID_1 on x_d + Δx_d - y, Δx_d learned by (4.3); Δu = PID_1[Δx_d] recorded
// from a second PID_1 that sees only Δx_d (the series branch of Figure 4.3(a)).
Phase1 run_phase1() {
  Phase1 r;
  const int n = samples(kH);
  const Eigen::VectorXd xd = reference_um(kH);
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(n), next(n), e(n), du(n), u(n), e_true(n);
  iterum::plant::LpmPlant plant(lpm(1), kH, kSubsteps);
  LocalPid pid1{PidTheta::section_4_3_pid1(), kH}, branch{PidTheta::section_4_3_pid1(), kH};
  const iterum::learning::PTypeIlc ilc(kLambda, 1);
  for (int trial = 1; trial <= kTrials; ++trial) {
    plant.reset({0.0, 0.0});
    pid1.reset();
    branch.reset();
    for (int k = 0; k < n; ++k) {
      const double y_um = plant.measured_position_m() * 1e6;
      e[k] = xd[k] - y_um;
      e_true[k] = xd[k] - plant.position_m() * 1e6;
      u[k] = pid1.update(xd[k] + dx[k] - y_um);  // (4.2)
      du[k] = branch.update(dx[k]);
      plant.step(u[k]);
    }
    r.measured.push_back(tracking_metrics(e));
    r.truth.push_back(tracking_metrics(e_true));
    if (ilc.update(dx, e, next) != iterum::learning::UpdateStatus::kOk) break;  // (4.3)
    dx = next;
  }
  r.e_um = e;
  r.delta_u_V = du;
  r.u_V = u;
  return r;
}

const Phase1& phase1() {
  static const Phase1 r = run_phase1();
  return r;
}

struct PidRun {
  bool finite = true;
  TrackingMetrics measured;
};

// Phase 3: a PID alone (no ILC) on the section 4.3 reference.
PidRun run_pid_alone(const PidTheta& g, double h, std::uint64_t seed) {
  const Eigen::VectorXd xd = reference_um(h);
  Eigen::VectorXd e(xd.size());
  iterum::plant::LpmPlant plant(lpm(seed), h, kSubsteps);
  LocalPid pid{g, h};
  PidRun r;
  for (Eigen::Index k = 0; k < xd.size(); ++k) {
    const double y_um = plant.measured_position_m() * 1e6;
    e[k] = xd[k] - y_um;
    if (!std::isfinite(e[k]) || std::abs(e[k]) > 1e7) {  // 10 m off: diverged
      r.finite = false;
      return r;
    }
    plant.step(pid.update(e[k]));
  }
  r.measured = tracking_metrics(e);
  return r;
}

// ρ = (1 - (1-λ)^19) / (1-λ)^19: if the closed loop passes the reference exactly at the
// frequencies of e (T ≈ 1 well below its ~40 Hz bandwidth), (4.3) gives
// e_i = (1-λ)^{i-1} e_1 and Δx_d,20 = (1 - (1-λ)^19) e_1, hence Δu_20 = PID_1[Δx_d,20]
// = ρ PID_1[e_20]: the fit should return θ_2 ≈ ρ θ_1.
double rho() {
  const double g = std::pow(1 - kLambda, kTrials - 1);
  return (1 - g) / g;
}

PidFitResult fit_phase1(RegressorForm form = RegressorForm::kSampledPid, Eigen::Index first = 0,
                        Eigen::Index count = -1) {
  const Phase1& p = phase1();
  const PidAutotuner tuner(config(kH, form));
  return count < 0 ? tuner.fit(p.e_um, p.delta_u_V) : tuner.fit(p.e_um, p.delta_u_V, first, count);
}

// t ∈ [0.1 s, 1.9 s]: the first half period without the two velocity reversals (t = 0, 2 s).
PidFitResult fit_without_reversals() {
  return fit_phase1(RegressorForm::kSampledPid, std::lround(0.1 / kH), std::lround(1.8 / kH));
}

}  // namespace

TEST(Chapter4Lpm, Pid1AloneMatchesSection4_3) {
  const TrackingMetrics m = phase1().measured.front();  // trial 1: Δx_d = 0, PID_1 alone
  std::printf("PID1 alone: e_RMS %.3f um, e_MAX %.3f um (thesis 12.9, 28.3); true-error e_RMS %.3f\n", m.e_rms,
              m.e_max, phase1().truth.front().e_rms);
  EXPECT_NEAR(m.e_rms, 12.9, 0.03 * 12.9);  // calibrated through A: a check of the setup, not a result
  EXPECT_NEAR(m.e_max, 28.3, 0.10 * 28.3);  // not calibrated: 26 µm
  // The chosen reference is feasible for the stage of Table 4.1.
  const iterum::plant::LpmParameters spec;
  EXPECT_LT(2 * kAmplitudeUm * 1e-6, spec.travel_m);
  EXPECT_LT(kAmplitudeUm * 1e-6 * 2 * M_PI / kPeriodS, spec.max_velocity_m_s);
}

TEST(Chapter4Lpm, IlcConvergesByOneMinusLambdaPerTrial) {
  const auto& m = phase1().measured;
  ASSERT_EQ(m.size(), static_cast<std::size_t>(kTrials));
  std::printf("ILC e_RMS / e_MAX (um):");
  for (const std::size_t i : {1u, 2u, 5u, 10u, 15u, 20u}) {
    std::printf("  trial %zu: %.3f / %.3f", i, m[i - 1].e_rms, m[i - 1].e_max);
  }
  std::printf("\n  (thesis trial 20: 0.82 / 2.1)\n");
  for (std::size_t i = 1; i < 15; ++i) EXPECT_NEAR(m[i].e_rms / m[i - 1].e_rms, 1 - kLambda, 0.01) << "trial " << i + 1;
  EXPECT_NEAR(m.back().e_rms, 0.82, 0.15 * 0.82);  // 0.75 µm: 9 % below the thesis
  EXPECT_LT(m.back().e_max, 2 * 2.1);              // 2.8 µm: above the thesis' 2.1 µm
}

TEST(Chapter4Lpm, DeltaUIsPid1OfTheReferenceAdjustment) {
  // Figure 4.3(a): the series branch's output equals the total control minus PID_1[e].
  const Phase1& p = phase1();
  LocalPid pid1{PidTheta::section_4_3_pid1(), kH};
  double worst = 0.0;
  for (Eigen::Index k = 0; k < p.e_um.size(); ++k) {
    worst = std::max(worst, std::abs(p.u_V[k] - pid1.update(p.e_um[k]) - p.delta_u_V[k]));
  }
  EXPECT_LT(worst, 1e-9 * p.u_V.cwiseAbs().maxCoeff());
}

TEST(Chapter4Lpm, Phase2FitOfTheTwentiethTrial) {
  const PidFitResult s = fit_phase1();
  const PidFitResult c = fit_phase1(RegressorForm::kContinuousTime);
  ASSERT_EQ(s.status, PidFitStatus::kOk);
  ASSERT_EQ(c.status, PidFitStatus::kOk);
  const PidTheta pid1 = PidTheta::section_4_3_pid1(), thesis = PidTheta::section_4_3_pid2();
  std::printf("PID2 (sampled form):    Kp2 %.4f Ki2 %.4f Kd2 %.6f  residual %.3g of %.3g V\n", s.pid2.kp_V_per_um,
              s.pid2.ki_V_per_um_s, s.pid2.kd_V_s_per_um, s.residual_rms_V, s.filtered_delta_u_rms_V);
  std::printf("PID2 (continuous form): Kp2 %.4f Ki2 %.4f Kd2 %.6f\n", c.pid2.kp_V_per_um, c.pid2.ki_V_per_um_s,
              c.pid2.kd_V_s_per_um);
  std::printf("thesis (4.17):          Kp2 0.7436 Ki2 0.2612 Kd2 0.005100;  rho*PID1: %.4f %.4f %.6f\n",
              rho() * pid1.kp_V_per_um, rho() * pid1.ki_V_per_um_s, rho() * pid1.kd_V_s_per_um);
  EXPECT_NEAR(s.pid2.kp_V_per_um, thesis.kp_V_per_um, 0.05 * thesis.kp_V_per_um);  // reproduces
  // K_p2 and K_i2 are what the ILC's geometry predicts, ρ θ_1 with ρ = 16.56 (K_p2/K_p1 in
  // the thesis is 16.52); the thesis' K_i2 = 0.2612 is not (ρ K_i1 = 0.50): we find 0.50.
  EXPECT_NEAR(s.pid2.kp_V_per_um, rho() * pid1.kp_V_per_um, 0.02 * rho() * pid1.kp_V_per_um);
  EXPECT_NEAR(s.pid2.ki_V_per_um_s, rho() * pid1.ki_V_per_um_s, 0.03 * rho() * pid1.ki_V_per_um_s);
  // K_d2 does not reproduce: the whole-cycle fit gives K_d2 < 0 (see the next test).
  EXPECT_LT(s.pid2.kd_V_s_per_um, 0.0);
  // The two realisations of (4.10) agree at 10 kHz, K_d to O(K_p h) (the half-sample shift
  // between a held e and its rectangular sum / backward difference).
  EXPECT_NEAR(c.pid2.kp_V_per_um, s.pid2.kp_V_per_um, 1e-3 * s.pid2.kp_V_per_um);
  EXPECT_NEAR(c.pid2.ki_V_per_um_s, s.pid2.ki_V_per_um_s, 1e-3 * s.pid2.ki_V_per_um_s);
  EXPECT_NEAR(c.pid2.kd_V_s_per_um, s.pid2.kd_V_s_per_um, 2 * s.pid2.kp_V_per_um * kH);
}

TEST(Chapter4Lpm, VelocityReversalsDriveKd2Negative) {
  // Around the reversals (t = 0 and 2 s) the Coulomb force jumps by 2 f_c = 6 N and the
  // ILC-learned e_20 keeps sharp residual spikes that are not a PID image of Δu there;
  // these samples alone pull K_d2 below zero. Without them K_d2 is positive and near ρ K_d1.
  const PidFitResult w = fit_without_reversals();
  ASSERT_EQ(w.status, PidFitStatus::kOk);
  std::printf("PID2 on t in [0.1, 1.9] s: Kp2 %.4f Ki2 %.4f Kd2 %.6f\n", w.pid2.kp_V_per_um, w.pid2.ki_V_per_um_s,
              w.pid2.kd_V_s_per_um);
  const double rho_kd1 = rho() * PidTheta::section_4_3_pid1().kd_V_s_per_um;
  EXPECT_GT(w.pid2.kd_V_s_per_um, 0.5 * rho_kd1);
  EXPECT_LT(w.pid2.kd_V_s_per_um, 1.5 * rho_kd1);
  EXPECT_NEAR(w.pid2.kp_V_per_um, 0.7436, 0.05 * 0.7436);
}

TEST(Chapter4Lpm, WholeCycleTunedPidIsRejected) {
  const auto f = combine_pid1_pid2(PidTheta::section_4_3_pid1(), fit_phase1().pid2);
  EXPECT_EQ(f.status, FinalPidStatus::kNegativeGain);  // K_d = 0.0002 + K_d2 < 0
  EXPECT_FALSE(run_pid_alone(f.gains, kH, 11).finite);  // negative damping: it diverges
}

TEST(Chapter4Lpm, ThesisFinalPidReproducesFigure4_9At10kHz) {
  const double pid1 = phase1().measured.front().e_rms;
  const PidRun r = run_pid_alone(PidTheta::section_4_3_final(), kH, 12);
  ASSERT_TRUE(r.finite);
  std::printf("thesis final PID alone: e_RMS %.3f um, e_MAX %.3f um (thesis 0.81, 1.63)\n", r.measured.e_rms,
              r.measured.e_max);
  EXPECT_NEAR(r.measured.e_rms, 0.81, 0.10 * 0.81);
  EXPECT_LT(r.measured.e_rms, pid1 / 10);
}

TEST(Chapter4Lpm, FinalPidNeedsASampleTimeBelow0_25ms) {
  EXPECT_FALSE(run_pid_alone(PidTheta::section_4_3_final(), 1e-3, 13).finite);  // 1 kHz: b K_d h = 7.9
  EXPECT_FALSE(run_pid_alone(PidTheta::section_4_3_final(), 0.26e-3, 13).finite);
  EXPECT_TRUE(run_pid_alone(PidTheta::section_4_3_final(), 0.24e-3, 13).finite);
  EXPECT_TRUE(run_pid_alone(PidTheta::section_4_3_pid1(), 1e-3, 13).finite);
}

TEST(Chapter4Lpm, ReversalFreeTunedPidIsTenTimesBetter) {
  const auto f = combine_pid1_pid2(PidTheta::section_4_3_pid1(), fit_without_reversals().pid2);
  ASSERT_EQ(f.status, FinalPidStatus::kOk);
  const PidRun r = run_pid_alone(f.gains, kH, 14);
  ASSERT_TRUE(r.finite);
  std::printf("our tuned PID (Kp %.4f Ki %.4f Kd %.6f) alone: e_RMS %.3f um, e_MAX %.3f um\n", f.gains.kp_V_per_um,
              f.gains.ki_V_per_um_s, f.gains.kd_V_s_per_um, r.measured.e_rms, r.measured.e_max);
  EXPECT_LT(r.measured.e_rms, phase1().measured.front().e_rms / 10);
}

namespace {

struct StepRun {
  std::vector<StepResponseMetrics> steps;
  TrackingMetrics whole;
};

// Non-repetitive set points of Figure 4.10 (vertical scale 10^4 µm), each held 0.5 s,
// after 0.1 s at rest at 0 (so that no step falls on the PID's first sample, whose
// derivative is 0 by convention). derivative_on_measurement: K_d acts on -ẏ instead of ė
// (no derivative kick); (4.1) is on ė, this variant is only for the report.
StepRun run_steps(const PidTheta& g, bool derivative_on_measurement = false) {
  const double setpoints_um[] = {10000.0, 30000.0, 15000.0, 25000.0, 0.0};
  const int hold = static_cast<int>(std::lround(0.5 / kH));
  iterum::plant::LpmPlant plant(lpm(21), kH, kSubsteps);
  PidTheta pi = g;
  if (derivative_on_measurement) pi.kd_V_s_per_um = 0.0;
  LocalPid pid{pi, kH}, dy{{0.0, 0.0, g.kd_V_s_per_um}, kH};
  auto control = [&](double target, double y_um) {
    const double d = dy.update(-y_um);
    return pid.update(target - y_um) + (derivative_on_measurement ? d : 0.0);
  };
  for (int k = 0; k < static_cast<int>(std::lround(0.1 / kH)); ++k) {
    plant.step(control(0.0, plant.measured_position_m() * 1e6));
  }
  Eigen::VectorXd y(hold), e(hold * 5);
  StepRun r;
  double previous = 0.0;
  int i = 0;
  for (const double target : setpoints_um) {
    for (int k = 0; k < hold; ++k) {
      y[k] = plant.measured_position_m() * 1e6;
      e[i * hold + k] = target - y[k];
      plant.step(control(target, y[k]));
    }
    r.steps.push_back(step_response_metrics(y, previous, target, kH));
    previous = target;
    ++i;
  }
  r.whole = tracking_metrics(e);
  return r;
}

}  // namespace

TEST(Chapter4Lpm, StepSetpointsComparison) {
  const auto ours = combine_pid1_pid2(PidTheta::section_4_3_pid1(), fit_without_reversals().pid2);
  const struct {
    const char* name;
    PidTheta g;
  } controllers[] = {{"PID1", PidTheta::section_4_3_pid1()},
                     {"thesis final", PidTheta::section_4_3_final()},
                     {"ours (no reversals)", ours.gains}};
  auto print = [](const char* name, const StepRun& r) {
    std::printf("%-24s e_MAX %.1f um  e_RMS %.1f um\n", name, r.whole.e_max, r.whole.e_rms);
    for (const auto& s : r.steps) {
      std::printf("   rise %7.3f ms  settle(2%%) %7.3f ms  overshoot %6.2f %%\n", 1e3 * s.rise_time_s,
                  1e3 * s.settling_time_s, s.overshoot_percent);
    }
  };
  std::vector<StepRun> runs;
  for (const auto& c : controllers) {
    runs.push_back(run_steps(c.g));
    print(c.name, runs.back());
  }
  for (std::size_t c = 1; c < runs.size(); ++c) {
    for (std::size_t j = 0; j < runs[0].steps.size(); ++j) {
      const auto& base = runs[0].steps[j];
      const auto& tuned = runs[c].steps[j];
      ASSERT_TRUE(base.rose && base.settled && tuned.rose && tuned.settled);
      EXPECT_LT(tuned.rise_time_s, base.rise_time_s) << c << " step " << j;  // Figure 4.11
      EXPECT_LT(tuned.settling_time_s, base.settling_time_s) << c << " step " << j;
    }
    EXPECT_LT(runs[c].whole.e_rms, runs[0].whole.e_rms);
    // Every causal loop starts each step with the whole step as error.
    EXPECT_NEAR(runs[c].whole.e_max, runs[0].whole.e_max, 0.001 * runs[0].whole.e_max);
  }
  // For the report only: without the derivative kick of (4.1) on a step.
  for (const auto& c : controllers) {
    const std::string name = std::string(c.name) + ", D on y";
    print(name.c_str(), run_steps(c.g, true));
  }
}
