// Model-free gradient ILC (Huo, Freeman and Liu, "Model-free gradient iterative learning
// control for non-linear systems", IFAC 2019; IterativeLearningControl2.jl's ModelFreeILC):
// the gradient ILC a_{k+1} = a_k + beta H' e_k with H' e_k measured on the plant instead of
// computed from a model. For a time-invariant map H' = T H T (T: time reversal), so two
// probe rollouts give it: y(a_hat) and y(a_hat + alpha T e_k), a_hat the constant signal
// mean(a_k), and
//   a_{k+1} = a_k + (beta / alpha) T (y(a_hat + alpha T e_k) - y(a_hat)),
// exact for a linear map (any alpha), the Jacobian at a_hat for a smooth nonlinear one.
// Errors are e = r - y (TrialData::error_m()), so + beta H' e descends |e|^2.
#pragma once

#include <Eigen/Core>

#include "learning/p_type_ilc.hpp"  // UpdateStatus

namespace iterum::learning {

class ModelFreeIlc {
 public:
  // alpha: the probe's scale (signal units per error unit), beta: the step size; both
  // finite and > 0; n samples per trial (>= 1). Throws std::invalid_argument otherwise.
  ModelFreeIlc(double alpha, double beta, Eigen::Index n);

  double alpha() const { return alpha_; }
  double beta() const { return beta_; }
  Eigen::Index size() const { return n_; }

  // The first probe: a_hat, every sample mean(a_k).
  UpdateStatus mean_probe(const Eigen::Ref<const Eigen::VectorXd>& a, Eigen::Ref<Eigen::VectorXd> out) const;
  // The second probe: a_hat + alpha T e_k. out must not alias e.
  UpdateStatus perturbed_probe(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& e,
                               Eigen::Ref<Eigen::VectorXd> out) const;
  // a_{k+1} = a + (beta / alpha) T (y_perturbed - y_mean): the outputs of the two probes.
  // next must not alias y_mean or y_perturbed.
  UpdateStatus update(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& y_mean,
                      const Eigen::Ref<const Eigen::VectorXd>& y_perturbed, Eigen::Ref<Eigen::VectorXd> next) const;

 private:
  double alpha_, beta_, step_;  // step_ = beta / alpha
  Eigen::Index n_;
};

}  // namespace iterum::learning
