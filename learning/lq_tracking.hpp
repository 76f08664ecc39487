// The structured solve shared by the predictive ILC (kRiccati) and the norm-optimal ILC:
//   du = argmin ||e - G du||^2 + mu ||du||^2 - 2 v'du,   i.e.  (G'G + mu I) du = G'e + v,
// on the lifted window of a LiftedModel, as a finite-horizon LQ tracking problem on its
// per-sample system x_{t+1} = A x_t + B du_t, z_t = Cs x_t + Ds du_t, x_0 = 0:
// a backward Riccati recursion once (constructor, O(N n^3)), then per solve one backward
// (costate) sweep and one forward sweep (O(N n^2)); never forms G. Pure: values in and out.
#pragma once

#include <Eigen/Core>

#include "learning/lifted_model.hpp"

namespace iterum::learning {

class LqTracking {
 public:
  // mu > 0 (finite). Throws std::invalid_argument when the recursion loses definiteness
  // or produces non-finite gains.
  LqTracking(const LiftedModel& model, double mu);

  double mu() const { return mu_; }

  // du = (G'G + mu I)^-1 (G'e + v_scale v) on `model` (the one the gains were built from;
  // it is not kept). Sizes are the caller's to check (e: N m, du and v: N p). v_scale = 0
  // leaves v unread. du must not alias e or v. No allocation.
  void solve(const LiftedModel& model, const Eigen::Ref<const Eigen::VectorXd>& e, Eigen::Ref<Eigen::VectorXd> du,
             double v_scale = 0.0, const Eigen::Ref<const Eigen::VectorXd>& v = Eigen::VectorXd()) const;

 private:
  double mu_;
  Eigen::MatrixXd K_;     // feedback gains K_t (N p x n), stacked
  Eigen::MatrixXd Rinv_;  // (Ds'Ds + mu I + B'P B)^-1 per t (N p x p), stacked
  mutable Eigen::VectorXd x_, xn_, s_, sn_, qu_;  // scratch: one solve at a time
};

}  // namespace iterum::learning
