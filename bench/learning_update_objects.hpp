// The objects each learning law's benchmark times (learning_updates_bench.cpp): the law built
// for a trial of N samples and the trial vectors it reads and writes, with the settings the
// shipped configs use. A header of the bench alone (not a library).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>

#include "learning/cross_coupled_ilc.hpp"
#include "learning/filtered_ilc.hpp"
#include "learning/gradient_ilc.hpp"
#include "learning/lifted_model.hpp"
#include "learning/model_free_ilc.hpp"
#include "learning/norm_optimal_ilc.hpp"
#include "learning/p_type_ilc.hpp"
#include "learning/predictive_ilc.hpp"
#include "learning/rbf_network.hpp"
#include "learning/repetitive_control.hpp"
#include "plant/lti_plant.hpp"

namespace iterum::bench_objects {

using Eigen::VectorXd;

constexpr double kSamplePeriodS = 0.4e-3;  // the thesis' 2.5 kHz: the trial lasts N x 0.4 ms
constexpr double kRamSampleS = 0.005;      // section 6.4's sampling of the ram (6.45)
constexpr int kHorizon = 4;                // section 6.4
constexpr double kGamma = 0.05;            // section 6.4

// ---- trial data ------------------------------------------------------------------------

// A smooth error record with a little deterministic "noise" (the cost does not depend on it).
inline VectorXd error_record(Eigen::Index n, double scale) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> d(-0.05, 0.05);
  VectorXd e(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    e[k] = scale * (std::sin(6.283185307179586 * static_cast<double>(k) / static_cast<double>(n)) + d(g));
  }
  return e;
}

// ---- the laws' objects -------------------------------------------------------------------

struct PTypeObjects {
  explicit PTypeObjects(int n) : ilc(0.5, 1), u(VectorXd::Zero(n)), e(error_record(n, 1e-6)), next(VectorXd::Zero(n)) {}
  void run() { benchmark::DoNotOptimize(ilc.update(u, e, next)); }
  learning::PTypeIlc ilc;
  VectorXd u, e, next;
};

learning::RbfParameters rbf_parameters(int n) {
  learning::RbfParameters p;
  p.centres = 101;                                       // section 3.4
  p.period_s = n * kSamplePeriodS;                       // the trial at 2.5 kHz (6 s at N = 15000)
  p.spread_s = learning::RbfNetwork::rule_of_thumb_spread_s(p.centres, p.period_s);  // 0.042 s at 6 s
  return p;
}

struct RbfObjects {
  explicit RbfObjects(int n) : net(rbf_parameters(n), kSamplePeriodS, n), e(error_record(n, 1e-6)) {}
  void run() { benchmark::DoNotOptimize(net.adapt_trial(e)); }
  // One trial of the online variant: the output that enters sample k's reference, then (3.6)
  // with that sample's error.
  double run_online() {
    double sink = 0.0;
    for (Eigen::Index k = 0; k < e.size(); ++k) {
      sink += net.output_at_sample_m(k);
      net.adapt_at_sample(k, e[k]);
    }
    return sink;
  }
  learning::RbfNetwork net;
  VectorXd e;
};

struct RcObjects {
  explicit RcObjects(int n)
      : rc(learning::RepetitiveControl::delay_compensating(0.4, n, n / 2)),
        u_two_back(VectorXd::Zero(n)),
        e_two_back(error_record(n, 1e-3)),
        e_last(error_record(n, 1e-3)),
        next(VectorXd::Zero(n)) {}
  void run() { benchmark::DoNotOptimize(rc.update(u_two_back, e_two_back, e_last, next)); }
  learning::RepetitiveControl rc;
  VectorXd u_two_back, e_two_back, e_last, next;
};

struct ModelFreeObjects {
  explicit ModelFreeObjects(int n)
      : ilc(1.0, 0.5, n),
        a(VectorXd::Zero(n)),
        y_mean(error_record(n, 1e-3)),
        y_perturbed(error_record(n, 2e-3)),
        next(VectorXd::Zero(n)) {}
  void run() { benchmark::DoNotOptimize(ilc.update(a, y_mean, y_perturbed, next)); }
  learning::ModelFreeIlc ilc;
  VectorXd a, y_mean, y_perturbed, next;
};

struct FilteredObjects {
  explicit FilteredObjects(int n)
      : ilc({0.5, 0.0, 1}, {2, 200.0}, kSamplePeriodS), u(VectorXd::Zero(n)), e(error_record(n, 1e-6)),
        next(VectorXd::Zero(n)) {}
  void run() { benchmark::DoNotOptimize(ilc.update(u, e, next)); }
  learning::FilteredIlc ilc;
  VectorXd u, e, next;
};

// Two axes of N samples each, cross-coupled (the gantry's law, learning/cross_coupled_ilc.hpp):
// each axis' filtered ILC as above, then the coupling on e1 - e2 with its own L and Q.
struct CrossCoupledObjects {
  explicit CrossCoupledObjects(int n)
      : y1({0.5, 0.0, 1}, {2, 200.0}, kSamplePeriodS),
        y2({0.5, 0.0, 1}, {2, 200.0}, kSamplePeriodS),
        coupling({0.5, 0.0, 1}, {2, 200.0}, kSamplePeriodS),
        u1(VectorXd::Zero(n)),
        u2(VectorXd::Zero(n)),
        e1(error_record(n, 1e-6)),
        e2(0.7 * error_record(n, 1e-6)),
        next1(VectorXd::Zero(n)),
        next2(VectorXd::Zero(n)) {}
  void run() {
    benchmark::DoNotOptimize(y1.update(u1, e1, next1));
    benchmark::DoNotOptimize(y2.update(u2, e2, next2));
    benchmark::DoNotOptimize(coupling.update(e1, e2, next1, next2));
  }
  learning::FilteredIlc y1, y2;
  learning::CrossCoupling coupling;
  VectorXd u1, u2, e1, e2, next1, next2;
};

// The ram (6.45) as the project builds it for ch6 (supervisor/experiment.cpp): exact ZOH,
// delay-free discrete realisation, lifted over N samples.
inline const plant::StateSpace& ram_discrete() {
  static const plant::StateSpace d =
      plant::LtiPlant(plant::cascade_state_space(2.144e11, {{-125, 0}, {-1138, 0}, {-383, 1135}}), kRamSampleS)
          .delay_free_realisation();
  return d;
}

learning::PredictiveIlc build_law(int n, learning::PredictiveIlcSolver solver) {
  const plant::StateSpace& d = ram_discrete();
  learning::LiftedModelOptions o;
  o.build_dense = solver == learning::PredictiveIlcSolver::kDense;
  const learning::LiftedModel model = learning::LiftedModel::time_invariant(
      d.A, Eigen::MatrixXd(d.B), Eigen::MatrixXd(d.C), Eigen::MatrixXd::Constant(1, 1, d.D), n, o);
  return learning::PredictiveIlc(model, kHorizon, kGamma, solver);  // keeps the structure only
}

struct PilcObjects {
  PilcObjects(int n, learning::PredictiveIlcSolver solver)
      : law(build_law(n, solver)), u(VectorXd::Zero(law.input_size())), e(error_record(law.error_size(), 1e-2)),
        next(VectorXd::Zero(law.input_size())) {}
  void run() { benchmark::DoNotOptimize(law.update(u, e, next)); }
  learning::PredictiveIlc law;
  VectorXd u, e, next;
};

// The gradient and norm-optimal ILC on the ram's window u(0..N-1) -> y(1..N) (ZOH: r = 1).
struct GradientObjects {
  explicit GradientObjects(int n)
      : ilc(ram_discrete().A, VectorXd(ram_discrete().B), Eigen::RowVectorXd(ram_discrete().C), 1, 1.5, n),
        u(VectorXd::Zero(n)), e(error_record(n, 1e-2)), next(VectorXd::Zero(n)) {}
  void run() { benchmark::DoNotOptimize(ilc.update(u, e, next)); }
  learning::GradientIlc ilc;
  VectorXd u, e, next;
};

learning::NormOptimalIlc build_norm_optimal(int n) {
  const plant::StateSpace& d = ram_discrete();
  return learning::NormOptimalIlc(d.A, VectorXd(d.B), Eigen::RowVectorXd(d.C), 1, 1.0, 0.01, 0.0, n);
}

struct NormOptimalObjects {
  explicit NormOptimalObjects(int n)
      : ilc(build_norm_optimal(n)), u(VectorXd::Zero(n)), e(error_record(n, 1e-2)), next(VectorXd::Zero(n)) {}
  void run() { benchmark::DoNotOptimize(ilc.update(u, e, next)); }
  learning::NormOptimalIlc ilc;
  VectorXd u, e, next;
};

}  // namespace iterum::bench_objects
