#include "learning/lq_tracking.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace iterum::learning {

// Cost sum_t ||e_t - z_t||^2 + mu ||du_t||^2 - 2 v_t'du_t; cost-to-go x'P_t x - 2 s_t'x + const,
// P_N = 0:
//   R_t = Ds'Ds + mu I + B'P_{t+1}B,  S_t = Ds'Cs + B'P_{t+1}A,  K_t = R_t^-1 S_t,
//   P_t = Cs'Cs + A'P_{t+1}A - S_t'K_t.
LqTracking::LqTracking(const LiftedModel& model, double mu) : mu_(mu) {
  if (!(mu > 0.0) || !std::isfinite(mu)) throw std::invalid_argument("LqTracking: mu must be positive and finite");
  const Eigen::Index n = model.states(), p = model.inputs();
  x_.setZero(n);
  xn_.setZero(n);
  s_.setZero(n);
  sn_.setZero(n);
  qu_.setZero(p);
  const int N = model.trial_samples();
  K_.resize(Eigen::Index{N} * p, n);
  Rinv_.resize(Eigen::Index{N} * p, p);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  const Eigen::MatrixXd Ip = Eigen::MatrixXd::Identity(p, p);
  for (int t = N - 1; t >= 0; --t) {
    const Eigen::MatrixXd& A = model.A(t);
    const Eigen::MatrixXd& B = model.B(t);
    const Eigen::MatrixXd& Cs = model.shifted_C(t);
    const Eigen::MatrixXd& Ds = model.shifted_D(t);
    const Eigen::MatrixXd PB = P * B;
    const Eigen::MatrixXd R = Ds.transpose() * Ds + mu * Ip + B.transpose() * PB;
    const Eigen::MatrixXd S = Ds.transpose() * Cs + PB.transpose() * A;
    const Eigen::LLT<Eigen::MatrixXd> llt(R);
    if (llt.info() != Eigen::Success) throw std::invalid_argument("LqTracking: Riccati recursion lost positive definiteness");
    const Eigen::MatrixXd Rinv = llt.solve(Ip);
    const Eigen::MatrixXd K = Rinv * S;
    Rinv_.middleRows(Eigen::Index{t} * p, p) = Rinv;
    K_.middleRows(Eigen::Index{t} * p, p) = K;
    Eigen::MatrixXd Pn = Cs.transpose() * Cs + A.transpose() * P * A - S.transpose() * K;
    P = 0.5 * (Pn + Pn.transpose());
  }
  if (!K_.allFinite() || !Rinv_.allFinite()) throw std::invalid_argument("LqTracking: Riccati recursion produced non-finite gains");
}

void LqTracking::solve(const LiftedModel& model, const Eigen::Ref<const Eigen::VectorXd>& e,
                       Eigen::Ref<Eigen::VectorXd> du, double v_scale, const Eigen::Ref<const Eigen::VectorXd>& v) const {
  const int N = model.trial_samples();
  const Eigen::Index p = model.inputs(), q = model.outputs();
  // Backward (costate) sweep: q_t = Ds'e_t + v_t + B's_{t+1}; feedforward k_t = R_t^-1 q_t
  // (kept in du); s_t = Cs'e_t + A's_{t+1} - K_t'q_t, s_N = 0.
  sn_.setZero();
  for (int t = N - 1; t >= 0; --t) {
    const auto et = e.segment(Eigen::Index{t} * q, q);
    const auto Kt = K_.middleRows(Eigen::Index{t} * p, p);
    qu_.noalias() = model.shifted_D(t).transpose() * et;
    if (v_scale != 0.0) qu_.noalias() += v_scale * v.segment(Eigen::Index{t} * p, p);
    qu_.noalias() += model.B(t).transpose() * sn_;
    du.segment(Eigen::Index{t} * p, p).noalias() = Rinv_.middleRows(Eigen::Index{t} * p, p) * qu_;
    s_.noalias() = model.shifted_C(t).transpose() * et;
    s_.noalias() += model.A(t).transpose() * sn_;
    s_.noalias() -= Kt.transpose() * qu_;
    s_.swap(sn_);
  }
  // Forward sweep: du_t = k_t - K_t x_t, x_{t+1} = A x_t + B du_t, x_0 = 0.
  x_.setZero();
  for (int t = 0; t < N; ++t) {
    auto dut = du.segment(Eigen::Index{t} * p, p);
    dut.noalias() -= K_.middleRows(Eigen::Index{t} * p, p) * x_;
    xn_.noalias() = model.A(t) * x_;
    xn_.noalias() += model.B(t) * dut;
    x_.swap(xn_);
  }
}

}  // namespace iterum::learning
