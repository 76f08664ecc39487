#include "learning/predictive_ilc.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "learning/lifted_model.hpp"
#include "learning/metrics.hpp"
#include "learning/p_type_ilc.hpp"

using namespace iterum::learning;

namespace {

struct Discrete {
  Eigen::MatrixXd A, B, C, D;
};

// K / ((s + p1)(s + p2)((s + sigma)^2 + w^2)) as a cascade of sections (well scaled, unlike
// the companion form with its 1e11 coefficients), discretised by exact zero-order hold:
// exp([A B; 0 0] T) = [Ad Bd; 0 I].
Discrete injection_moulding(double K, double p1, double p2, double sigma, double w, double T) {
  Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(4, 4), Bc = Eigen::MatrixXd::Zero(4, 1), Cc = Eigen::MatrixXd::Zero(1, 4);
  Ac(0, 0) = -p1;                        // x1' = -p1 x1 + u
  Ac(1, 0) = 1.0;                        // x2' = -p2 x2 + x1
  Ac(1, 1) = -p2;
  Ac(2, 3) = 1.0;                        // x3' = x4
  Ac(3, 1) = 1.0;                        // x4' = -(sigma^2 + w^2) x3 - 2 sigma x4 + x2
  Ac(3, 2) = -(sigma * sigma + w * w);
  Ac(3, 3) = -2.0 * sigma;
  Bc(0, 0) = 1.0;
  Cc(0, 2) = K;                          // y = K x3
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(5, 5);
  M.topLeftCorner(4, 4) = Ac * T;
  M.topRightCorner(4, 1) = Bc * T;
  const Eigen::MatrixXd E = M.exp();
  return {E.topLeftCorner(4, 4), E.topRightCorner(4, 1), Cc, Eigen::MatrixXd::Zero(1, 1)};
}

constexpr double kT = 0.005;  // s, section 6.4
constexpr int kN = 200;       // trial length (samples): 1 s, one period of sin(0.0314 t)
constexpr int kHorizon = 4;   // h, section 6.4
constexpr double kGamma = 0.05;
constexpr double kNoiseSigma = 0.01;  // our choice: 1 % of the unit set-point
constexpr std::uint64_t kNoiseSeed = 42;

Discrete plant_6_45() { return injection_moulding(2.144e11, 125, 1138, 383, 1135, kT); }  // thesis (6.45)
Discrete model_6_46() { return injection_moulding(2e11, 100, 1100, 383, 1135, kT); }      // thesis (6.46)

LiftedModel lifted(const Discrete& d, int N, bool dense = true) {
  LiftedModelOptions o;
  o.build_dense = dense;
  return LiftedModel::time_invariant(d.A, d.B, d.C, d.D, N, o);
}

// Standard normals by Box-Muller on mt19937_64 bits (std::normal_distribution is not the
// same on every standard library; this is).
class Gauss {
 public:
  explicit Gauss(std::uint64_t seed) : g_(seed) {}
  double operator()() {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform())), th = 6.283185307179586 * uniform();
    spare_ = r * std::sin(th);
    have_spare_ = true;
    return r * std::cos(th);
  }

 private:
  double uniform() { return (static_cast<double>(g_() >> 11) + 0.5) / 9007199254740992.0; }
  std::mt19937_64 g_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

struct Scenario {
  const char* name;
  bool model_error;  // controller uses (6.46), plant is (6.45)
  bool noise;        // white N(0, kNoiseSigma^2) on the measured output, new every trial
  bool disturbance;  // sin(0.0314 t), t the sample index, added to the plant output
};
const Scenario kScenarios[4] = {{"(1) no uncertainty", false, false, false},
                                {"(2) model error", true, false, false},
                                {"(3) model error + noise", true, true, false},
                                {"(4) model error + noise + sin(0.0314 t)", true, true, true}};

enum class Law { kPredictive, kPType, kPTypeUnshifted };

// Section 6.4 simulation: unit set-point y_d(t) = 1 for t >= 1 from x(0) = 0, input
// learned from u_1 = 0 (no feedback: the plant is stable, the ILC is pure feedforward).
// Each trial runs t = 0..N; the lifted window is y(1..N) (relative degree 1). Returns the
// true tracking error e_RMS over the window per trial (the disturbance is part of the
// true output, the noise is not).
std::vector<double> run_trials(Law law, const Scenario& s, int trials) {
  const Discrete P = plant_6_45(), M = s.model_error ? model_6_46() : plant_6_45();
  const PredictiveIlc predictive(lifted(M, kN), kHorizon, kGamma);
  // Pure P-type of Figures 6.5-6.7 with gain 0.5 on time-aligned vectors t = 0..N: shift =
  // relative degree (1) reads e(t+1) for u(t); u(N) reaches no output in the window.
  const PTypeIlc ptype(0.5, law == Law::kPTypeUnshifted ? 0 : 1);
  Gauss noise(kNoiseSeed);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(kN + 1), next(kN + 1), e_measured(kN + 1), e_true(kN + 1), x(4);
  std::vector<double> rms;
  for (int i = 0; i < trials; ++i) {
    x.setZero();
    for (int t = 0; t <= kN; ++t) {
      double y = (P.C * x)(0, 0);
      if (s.disturbance) y += std::sin(0.0314 * t);
      const double yd = t >= 1 ? 1.0 : 0.0;
      e_true[t] = yd - y;
      e_measured[t] = e_true[t] - (s.noise ? kNoiseSigma * noise() : 0.0);
      x = P.A * x + P.B * u[t];
    }
    rms.push_back(tracking_metrics(e_true.tail(kN)).e_rms);
    if (law == Law::kPredictive) {
      EXPECT_EQ(predictive.update(u.head(kN), e_measured.tail(kN), next.head(kN)), UpdateStatus::kOk);
      next[kN] = 0.0;
    } else {
      EXPECT_EQ(ptype.update(u, e_measured, next), UpdateStatus::kOk);
    }
    u = next;
  }
  return rms;
}

double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); }

// The integrator y(t+1) = y(t) + u(t) over N = 3 samples: G lower-triangular ones.
LiftedModel integrator3() {
  const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 1);
  return LiftedModel::time_invariant(one, one, one, Eigen::MatrixXd::Zero(1, 1), 3);
}

// Hand-computed: h = 2 (a = 5, b = 3), gamma = 5 (gamma / a = 1): L = (3/5) (G'G + I)^-1 G',
// G'G + I = [4 2 1; 2 3 1; 1 1 2], det 13, inverse [5 -3 -1; -3 7 -2; -1 -2 8] / 13.
Eigen::MatrixXd integrator3_gain() {
  Eigen::MatrixXd L(3, 3);
  L << 15, 6, 3, -9, 12, 6, -3, -9, 15;
  return L / 65.0;
}

}  // namespace

TEST(PredictiveIlc, WeightsAOfSixSeventeenAndBOfSixNineteen) {
  EXPECT_DOUBLE_EQ(predictive_a(1), 1.0);
  EXPECT_DOUBLE_EQ(predictive_b(1), 1.0);
  EXPECT_DOUBLE_EQ(predictive_a(4), 30.0);  // 1 + 4 + 9 + 16
  EXPECT_DOUBLE_EQ(predictive_b(4), 10.0);  // 1 + 2 + 3 + 4
  EXPECT_DOUBLE_EQ(predictive_b(7) / predictive_a(7), 3.0 / 15.0);  // b/a = 3 / (2h + 1)
  EXPECT_THROW(predictive_a(0), std::invalid_argument);
}

TEST(PredictiveIlc, ThreeSampleUpdateByHand) {
  for (auto solver : {PredictiveIlcSolver::kDense, PredictiveIlcSolver::kRiccati}) {
    const PredictiveIlc ilc(integrator3(), 2, 5.0, solver);
    Eigen::VectorXd u(3), e(3), next(3);
    u << 1, 2, 3;
    e << 1, 1, 1;
    ASSERT_EQ(ilc.update(u, e, next), UpdateStatus::kOk);
    EXPECT_NEAR(next[0], 1 + 24.0 / 65, 1e-14);  // (6.20): u + L e, L e = (24, 9, 3) / 65
    EXPECT_NEAR(next[1], 2 + 9.0 / 65, 1e-14);
    EXPECT_NEAR(next[2], 3 + 3.0 / 65, 1e-14);
    if (solver == PredictiveIlcSolver::kDense) {
      EXPECT_LT((ilc.learning_matrix() - integrator3_gain()).cwiseAbs().maxCoeff(), 1e-15);
    } else {
      EXPECT_THROW(ilc.learning_matrix(), std::logic_error);
    }
  }
}

TEST(PredictiveIlc, RejectsBadWeightsAndInputs) {
  const auto model = integrator3();
  EXPECT_THROW(PredictiveIlc(model, 0, 0.05), std::invalid_argument);
  EXPECT_THROW(PredictiveIlc(model, 4, 0.0), std::invalid_argument);
  EXPECT_THROW(PredictiveIlc(model, 4, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(PredictiveIlc(model.structure_only(), 4, 0.05, PredictiveIlcSolver::kDense), std::invalid_argument);
  EXPECT_NO_THROW(PredictiveIlc(model.structure_only(), 4, 0.05, PredictiveIlcSolver::kRiccati));
  const PredictiveIlc ilc(model, 4, 0.05);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3), e = Eigen::VectorXd::Ones(3), next(3), shorter(2);
  EXPECT_EQ(ilc.update(u, e, shorter), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(ilc.update(shorter, e, next), UpdateStatus::kSizeMismatch);
  e[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ilc.update(u, e, next), UpdateStatus::kNonFinite);
}

TEST(PredictiveIlc, RiccatiFormEqualsDenseForLtiLtvMimoAndAnyRelativeDegree) {
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  auto random = [&](Eigen::Index r, Eigen::Index c, double scale) {
    Eigen::MatrixXd M(r, c);
    for (Eigen::Index i = 0; i < M.size(); ++i) M(i) = scale * d(g);
    return M;
  };
  auto check = [&](const LiftedModel& m, const char* what) {
    const PredictiveIlc dense(m, kHorizon, kGamma, PredictiveIlcSolver::kDense);
    const PredictiveIlc riccati(m, kHorizon, kGamma, PredictiveIlcSolver::kRiccati);
    const Eigen::VectorXd e = random(m.lifted_outputs(), 1, 1.0);
    Eigen::VectorXd du_dense(m.lifted_inputs()), du_riccati(m.lifted_inputs()), y(m.lifted_outputs());
    ASSERT_EQ(dense.increment(e, du_dense), UpdateStatus::kOk);
    ASSERT_EQ(riccati.increment(e, du_riccati), UpdateStatus::kOk);
    EXPECT_LT(relative_difference(du_riccati, du_dense), 1e-9) << what;
    ASSERT_EQ(riccati.apply_model(du_dense, y), UpdateStatus::kOk);
    EXPECT_LT(relative_difference(y, m.G() * du_dense), 1e-12) << what;
  };
  check(lifted(plant_6_45(), kN), "injection moulding (6.45), N = 200");
  check(lifted(model_6_46(), kN), "nominal model (6.46), N = 200");
  check(LiftedModel::time_invariant(random(3, 3, 0.5), random(3, 1, 1), random(1, 3, 1), random(1, 1, 1), 50),
        "LTI with feedthrough (r = 0)");
  Eigen::MatrixXd A2(2, 2), B2(2, 1), C2(1, 2);
  A2 << 0.6, 0.0, 1.0, 0.3;
  B2 << 1.0, 0.0;
  C2 << 0.0, 1.0;
  check(LiftedModel::time_invariant(A2, B2, C2, Eigen::MatrixXd::Zero(1, 1), 40), "relative degree 2");
  check(LiftedModel::time_invariant(random(4, 4, 0.4), random(4, 2, 1), random(2, 4, 1), Eigen::MatrixXd::Zero(2, 2),
                                    30),
        "2 x 2 MIMO");
  std::vector<Eigen::MatrixXd> A, B, C;
  for (int t = 0; t < 61; ++t) {
    A.push_back(random(3, 3, 0.5));
    B.push_back(random(3, 1, 1));
    C.push_back(random(1, 3, 1));
  }
  check(LiftedModel::time_varying(A, B, C, 60), "time-varying (6.1)");
}

TEST(PredictiveIlcObserver, UnitGainIsTheLawItselfAndHalfGainFollowsSixTwentyTwo) {
  const auto model = integrator3();
  const Eigen::MatrixXd L = integrator3_gain(), G = model.G();
  const PredictiveIlc law(model, 2, 5.0);
  PredictiveIlcObserver unit(model, 2, 5.0, 1.0);
  PredictiveIlcObserver half(model, 2, 5.0, 0.5, PredictiveIlcSolver::kRiccati);
  PredictiveIlcObserver half_matrix(model, 2, 5.0, Eigen::MatrixXd(0.5 * Eigen::MatrixXd::Identity(3, 3)));
  EXPECT_THROW(PredictiveIlcObserver(model, 2, 5.0, Eigen::MatrixXd::Identity(2, 2)), std::invalid_argument);

  Eigen::VectorXd u0(3), e0(3), e1(3), e2(3);
  u0 << 0.5, -1.0, 2.0;
  e0 << 1.0, 2.0, -1.0;
  e1 << 0.2, -0.4, 0.3;
  e2 << -0.1, 0.05, 0.2;
  Eigen::VectorXd next(3), next_law(3), next_matrix(3);

  // Trial 0: no prior, e_{0/0} = e_0.
  ASSERT_EQ(half.update(u0, e0, next), UpdateStatus::kOk);
  const Eigen::VectorXd u1 = next;
  EXPECT_LT((u1 - (u0 + L * e0)).norm(), 1e-14);
  // Trial 1 by hand: e_{1/0} = e_{0/0} - G (u1 - u0)  (6.22); e_{1/1} = e_{1/0} + K (e1 - e_{1/0})  (6.23).
  const Eigen::VectorXd e10 = e0 - G * (u1 - u0);
  const Eigen::VectorXd e11 = e10 + 0.5 * (e1 - e10);
  ASSERT_EQ(half.update(u1, e1, next), UpdateStatus::kOk);
  EXPECT_LT((half.error_estimate() - e11).norm(), 1e-14);
  EXPECT_LT((next - (u1 + L * e11)).norm(), 1e-14);  // (6.21)

  ASSERT_EQ(half_matrix.update(u0, e0, next_matrix), UpdateStatus::kOk);
  ASSERT_EQ(half_matrix.update(u1, e1, next_matrix), UpdateStatus::kOk);
  EXPECT_LT((next_matrix - next).norm(), 1e-14);

  // K = I: e_{i/i} = e_i, so (6.21) is (6.20) trial after trial.
  Eigen::VectorXd u = u0;
  for (const Eigen::VectorXd* e : {&e0, &e1, &e2}) {
    ASSERT_EQ(unit.update(u, *e, next), UpdateStatus::kOk);
    ASSERT_EQ(law.update(u, *e, next_law), UpdateStatus::kOk);
    EXPECT_LT((next - next_law).norm(), 1e-14);
    u = next;
  }
  unit.reset();
  EXPECT_FALSE(unit.has_prior());
  Eigen::VectorXd bad = e0;
  bad[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(half.update(u1, bad, next), UpdateStatus::kNonFinite);
}

TEST(PredictiveIlcTheorems, SixTwentyFourEigenvaluesMatchTheProofOfTheoremSixOne) {
  const auto m = lifted(plant_6_45(), 60);
  const Eigen::MatrixXd E = closed_loop_matrix(m.G(), kHorizon, kGamma);
  EXPECT_LT((E - E.transpose()).cwiseAbs().maxCoeff(), 1e-12);  // (6.24) is symmetric
  const Eigen::VectorXcd direct = closed_loop_eigenvalues(E);
  EXPECT_LT(direct.imag().cwiseAbs().maxCoeff(), 1e-12);
  Eigen::VectorXd real = direct.real();
  std::sort(real.data(), real.data() + real.size());
  const Eigen::VectorXd proof = theorem_6_1_eigenvalues(m.G(), kHorizon, kGamma);
  EXPECT_LT((real - proof).cwiseAbs().maxCoeff(), 1e-12);
  // (6.25): 1 - b/a < lambda < 1, b/a = 1/3 for h = 4.
  EXPECT_GT(proof.minCoeff(), 1.0 - 1.0 / 3.0);
  EXPECT_LT(proof.maxCoeff(), 1.0);
  EXPECT_NEAR(spectral_radius(E), proof.maxCoeff(), 1e-12);
  // The law's own matrix gives the same E.
  const PredictiveIlc law(m, kHorizon, kGamma);
  EXPECT_LT((closed_loop_matrix(m.G(), law) - E).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_THROW(closed_loop_matrix(Eigen::MatrixXd::Identity(5, 5), law), std::invalid_argument);
}

TEST(PredictiveIlcTheorems, LyapunovSolutionAndTheoremSixTwoBound) {
  const auto m = lifted(model_6_46(), 40);
  const Eigen::MatrixXd E = closed_loop_matrix(m.G(), kHorizon, kGamma);
  const Eigen::MatrixXd P = lyapunov_solution(0.5 * (E + E.transpose()));
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(40, 40);
  EXPECT_LT((E.transpose() * P * E - P + I).cwiseAbs().maxCoeff(), 1e-10);  // (6.28)
  EXPECT_THROW(lyapunov_solution(Eigen::MatrixXd::Identity(3, 3)), std::invalid_argument);  // rho = 1

  for (auto norm : {MatrixNorm::kInfinity, MatrixNorm::kSpectral}) {
    const ModelErrorBound bound = theorem_6_2_bound(m.G(), kHorizon, kGamma, norm);
    EXPECT_NEAR(bound.P_norm, matrix_norm(P, norm), 1e-9 * bound.P_norm);
    const double phi = bound.phi_upper;
    EXPECT_NEAR(bound.d * phi * phi + 2 * bound.c * phi - 1.0, 0.0, 1e-12);  // root of (6.33)
    EXPECT_LT(bound.phi_lower, 0.0);
    EXPECT_GT(phi, 0.0);
    EXPECT_DOUBLE_EQ(bound.phi_upper_with_b, phi / 10.0);
  }
  EXPECT_THROW(theorem_6_2_bound(Eigen::MatrixXd::Zero(3, 3), kHorizon, kGamma), std::invalid_argument);
}

TEST(InjectionMoulding, ZeroOrderHoldModelOfSixFortyFive) {
  const Discrete P = plant_6_45();
  // Exact ZOH keeps the DC gain: 2.144e11 / (125 * 1138 * (383^2 + 1135^2)).
  const double dc = 2.144e11 / (125.0 * 1138.0 * (383.0 * 383 + 1135.0 * 1135));
  const double dc_discrete = (P.C * (Eigen::MatrixXd::Identity(4, 4) - P.A).inverse() * P.B)(0, 0);
  EXPECT_NEAR(dc_discrete, dc, 1e-10 * dc);
  // Poles map to exp(p T) (to eigen-solver accuracy: Ad is far from normal).
  const std::complex<double> poles[] = {-125.0, -1138.0, {-383.0, 1135.0}, {-383.0, -1135.0}};
  const Eigen::VectorXcd eig = P.A.eigenvalues();
  for (const auto& p : poles) {
    EXPECT_LT((eig.array() - std::exp(p * kT)).abs().minCoeff(), 1e-10);
  }
  const auto m = lifted(P, kN);
  EXPECT_EQ(m.relative_degree(), 1);  // ZOH of a strictly proper plant: C B != 0
  EXPECT_NEAR(m.markov_parameters()(1), 0.394087, 1e-6);  // the step response after 5 ms
}

TEST(Section64, PredictiveAgainstPTypeInTheFourScenarios) {
  constexpr int kTrials = 50;
  const int report[] = {1, 2, 3, 5, 10, 20, 50};
  std::vector<std::vector<double>> pred(4), ptype(4);
  for (int s = 0; s < 4; ++s) {
    pred[s] = run_trials(Law::kPredictive, kScenarios[s], kTrials);
    ptype[s] = run_trials(Law::kPType, kScenarios[s], kTrials);
    std::printf("  %s: e_RMS  trial: predictive (h = 4, gamma = 0.05) | P-type (K = 0.5, shift 1)\n", kScenarios[s].name);
    for (int i : report) std::printf("    %3d: %.4e | %.4e\n", i, pred[s][i - 1], ptype[s][i - 1]);
  }
  for (int s = 0; s < 4; ++s) {
    const auto& a = pred[s];
    const auto& b = ptype[s];
    // What reproduces: the P-type learns faster early (its low-frequency rate |1 - 0.5 G(1)|
    // = 0.475 beats the predictive law's ~ 1 - b/a = 2/3) ...
    for (int i : {2, 3, 5, 10}) EXPECT_LT(b[i - 1], a[i - 1]) << kScenarios[s].name << " trial " << i;
    // ... and with noise both settle at the same floor (about 0.4-0.45 sigma).
    if (kScenarios[s].noise) {
      EXPECT_GT(a[kTrials - 1], 0.35 * kNoiseSigma);
      EXPECT_LT(a[kTrials - 1], 0.50 * kNoiseSigma);
      EXPECT_GT(b[kTrials - 1], 0.35 * kNoiseSigma);
      EXPECT_LT(b[kTrials - 1], 0.50 * kNoiseSigma);
    } else {
      // Without noise the predictive law wins late: its rate is uniform over frequency,
      // the P-type's high-frequency rate is 0.90.
      EXPECT_LT(a[kTrials - 1], b[kTrials - 1]) << kScenarios[s].name;
      for (int i = 1; i < kTrials && a[i] > 1e-12; ++i) EXPECT_LT(a[i], a[i - 1]);  // monotone
    }
  }
  // Scenario (1): per-trial contraction within the eigenvalues of (6.24), [0.667, 0.680].
  for (int i = 1; i < 30; ++i) {
    EXPECT_GT(pred[0][i] / pred[0][i - 1], 0.666);
    EXPECT_LT(pred[0][i] / pred[0][i - 1], 0.681);
  }
  EXPECT_NEAR(pred[0][9], 2.619e-2, 1e-4);
  EXPECT_NEAR(pred[1][9], 5.431e-2, 1e-4);
  EXPECT_NEAR(ptype[0][9], 1.248e-2, 1e-4);
  EXPECT_EQ(ptype[0], ptype[1]);  // the P-type uses no model: scenarios (1) and (2) coincide
}

TEST(Section64, ClosedLoopMatricesExplainTheComparison) {
  const auto true_model = lifted(plant_6_45(), kN), nominal = lifted(model_6_46(), kN);
  const Eigen::MatrixXd& Gt = true_model.G();
  const PredictiveIlc with_nominal(nominal, kHorizon, kGamma);
  // Scenario (1): E of (6.24), eigenvalues in [0.66717, 0.67968].
  const Eigen::VectorXd lambda = theorem_6_1_eigenvalues(Gt, kHorizon, kGamma);
  EXPECT_NEAR(lambda.minCoeff(), 0.667170, 1e-6);
  EXPECT_NEAR(lambda.maxCoeff(), 0.679682, 1e-6);
  // Scenarios (2)-(4): E = I - G_true L_nominal, not symmetric; still contracting.
  const Eigen::MatrixXd E2 = closed_loop_matrix(Gt, with_nominal);
  EXPECT_NEAR(spectral_radius(E2), 0.708373, 1e-5);
  EXPECT_NEAR(matrix_norm(E2, MatrixNorm::kSpectral), 0.723926, 1e-5);
  // P-type: E = I - 0.5 G is one Jordan block at 1 - 0.5 h_1 = 0.80296; its 2-norm 0.8987 is
  // sup |1 - 0.5 z G(z)| over the unit circle, reached at the Nyquist frequency.
  const Eigen::MatrixXd Ep = Eigen::MatrixXd::Identity(kN, kN) - 0.5 * Gt;
  EXPECT_NEAR(Ep(0, 0), 0.802957, 1e-6);
  EXPECT_NEAR(matrix_norm(Ep, MatrixNorm::kSpectral), 0.898739, 1e-5);
  EXPECT_NEAR(1.0 - 0.5 * true_model.markov_parameters().sum(), 0.474810, 1e-5);  // |1 - 0.5 G(1)| (DC)

  // Theorem 6.2 for the nominal model: ||dG|| = 0.2204 (sup-norm) is inside the printed bound
  // (6.29) (phi < 1.82) but not inside the bound that keeps the factor b (phi < 0.182), though
  // the loop converges (rho = 0.708): the certificate is conservative.
  const ModelErrorBound bound = theorem_6_2_bound(nominal.G(), kHorizon, kGamma, MatrixNorm::kInfinity);
  const double dG = matrix_norm(Gt - nominal.G(), MatrixNorm::kInfinity);
  EXPECT_NEAR(dG, 0.22039, 1e-4);
  EXPECT_NEAR(bound.phi_upper, 1.8236, 1e-3);
  EXPECT_LT(dG, bound.phi_upper);
  EXPECT_GT(dG, bound.phi_upper_with_b);
}

TEST(Section64, PTypeNotAlignedWithTheRelativeDegreeDiverges) {
  // u(t) += 0.5 e(t) (shift 0): E = I - 0.5 G S, S the one-sample delay, has all eigenvalues 1
  // and |1 - 0.5 G(-1)| = 1.10 > 1 at the Nyquist frequency: a slow high-frequency blow-up.
  const auto e = run_trials(Law::kPTypeUnshifted, kScenarios[0], 50);
  EXPECT_LT(e[4], 0.1);         // looks like it learns ...
  EXPECT_GT(e[49], 5.0 * e[0]);  // ... then grows (7.7 at trial 50)
}
