// Norm-optimal ILC (Amann, Owens and Rogers, "Iterative learning control for discrete-time
// systems with exponential rate of convergence", IEE Proc. Control Theory Appl. 143(2),
// 1996), with an input weight: per trial u_{i+1} minimises
//   J(u_{i+1}) = q |e_{i+1}|^2 + r |u_{i+1} - u_i|^2 + s |u_{i+1}|^2,   q > 0, r > 0, s >= 0,
// with e_{i+1} = e_i - G du predicted by the model (du = u_{i+1} - u_i). Setting dJ/du = 0:
//   (q G'G + (r + s) I) du = q G'e_i - s u_i,                                     (NO-1)
// that is du = (G'G + mu I)^-1 (G'e_i + v_i), mu = (r + s)/q, v_i = -(s/q) u_i.   (NO-2)
// (NO-2) is solved causally as Amann et al. do: a time-varying state feedback from a backward
// Riccati recursion (once, in the constructor) plus a feedforward from a backward costate
// pass over e_i (per trial), then a forward pass (learning/lq_tracking.hpp; O(N n^2) per
// trial, G never formed).
//
// Lifted window as GradientIlc's (learning/gradient_ilc.hpp): discrete SISO x+ = A x + B u,
// y = C x, relative degree r_d, y(r_d..r_d+N-1) = G u(0..N-1).
//
// Convergence on the exact model. s = 0: e_{i+1} = (I + G G' q/r)^-1 e_i, |e_{i+1}| <= |e_i|
// for every r > 0 (monotonic; the factor per singular value sigma is r / (q sigma^2 + r)).
// s > 0: u_i converges to the biased fixed point u* = (q G'G + s I)^-1 q G' y_d, i.e.
// (q G'G + s I) u* = q G' e_0 + q G'G u_0 (e_0, u_0 of any trial), at the rate
// r / (q sigma^2 + r + s) per singular value.
#pragma once

#include <Eigen/Core>

#include "learning/lifted_model.hpp"
#include "learning/lq_tracking.hpp"
#include "learning/p_type_ilc.hpp"  // UpdateStatus

namespace iterum::learning {

class NormOptimalIlc {
 public:
  // The model as GradientIlc takes it, weights q > 0, r > 0, s >= 0 (finite), a trial window
  // of n_inputs samples. Throws std::invalid_argument on sizes that do not fit, r_d < 1, a
  // Markov parameter below r_d that does not vanish, weights out of range.
  NormOptimalIlc(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& C, int relative_degree,
                 double q_weight, double r_weight, double s_weight, Eigen::Index n_inputs);

  double q_weight() const { return q_; }
  double r_weight() const { return r_; }
  double s_weight() const { return s_; }
  Eigen::Index size() const { return n_; }
  const LiftedModel& model() const { return model_; }  // per-sample system (no dense G)

  // (NO-2): next = u + du. next must not alias u or e. No allocation.
  UpdateStatus update(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& e,
                      Eigen::Ref<Eigen::VectorXd> next) const;

 private:
  double q_, r_, s_;
  Eigen::Index n_;
  LiftedModel model_;
  LqTracking riccati_;  // mu = (r + s) / q
};

}  // namespace iterum::learning
