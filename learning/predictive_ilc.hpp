// Predictive iterative learning control of thesis chapter 6: the trial-domain predictive
// law (6.20), its observer variant (6.21)-(6.23), and the convergence checks of
// Theorem 6.1 (closed-loop matrix E (6.24), its eigenvalues) and Theorem 6.2 (admissible
// model-error bound (6.29)-(6.31)). Pure library: values in, values out.
//
// Vectors are lifted over the window of LiftedModel (see lifted_model.hpp): u = u(0..N-1),
// e = y_d - y over y(r..r+N-1), r the relative degree. The input being learned is the
// plant input (feedforward, Remark 6.1).
//
// (6.20) is the minimiser of ||(b/a) e_i - G du||^2 + (gamma/a) ||du||^2 (norm-optimal ILC
// with a learning gain b/a = 3/(2h+1) <= 1): the horizon enters only through the scalars
// a, b, so the gain b (a G'G + gamma I)^-1 G' is a full N x N inverse, not an h x h one.
// Two equivalent solvers:
//   kDense   - the gain matrix is formed once (O(N^3) constructor, O(N^2) update);
//   kRiccati - the same minimiser as a finite-horizon LQ tracking problem on the
//              per-sample system (learning/lq_tracking.hpp, shared with the norm-optimal
//              ILC): a backward Riccati recursion in the constructor (O(N n^3)), one
//              backward and one forward sweep per update (O(N n^2)).
//              Never forms G, works for LTI and time-varying models, any N.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "learning/lifted_model.hpp"
#include "learning/lq_tracking.hpp"
#include "learning/p_type_ilc.hpp"  // UpdateStatus

namespace iterum::learning {

enum class PredictiveIlcSolver { kDense, kRiccati };

double predictive_a(int horizon);  // thesis (6.17): a = h(h+1)(2h+1)/6; throws if h < 1
double predictive_b(int horizon);  // thesis (6.19): b = h(h+1)/2; throws if h < 1

class PredictiveIlc {
 public:
  // horizon h >= 1, gamma > 0 (the weight of (6.14), gamma = h * gamma_bar). kDense needs
  // model.has_dense(). Throws std::invalid_argument otherwise.
  PredictiveIlc(const LiftedModel& model, int horizon, double gamma,
                PredictiveIlcSolver solver = PredictiveIlcSolver::kDense);

  int horizon() const { return horizon_; }
  double gamma() const { return gamma_; }
  double a() const { return a_; }
  double b() const { return b_; }
  PredictiveIlcSolver solver() const { return solver_; }
  Eigen::Index input_size() const { return model_.lifted_inputs(); }   // N p
  Eigen::Index error_size() const { return model_.lifted_outputs(); }  // N m
  const LiftedModel& model() const { return model_; }  // per-sample system (no dense G)

  // thesis (6.20): u_{i+1} = u_i + b (a G'G + gamma I)^-1 G' e_i. next must not alias u.
  UpdateStatus update(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& error,
                      Eigen::Ref<Eigen::VectorXd> next) const;
  // thesis (6.15)/(6.20): du = b (a G'G + gamma I)^-1 G' e. du must not alias e.
  UpdateStatus increment(const Eigen::Ref<const Eigen::VectorXd>& error, Eigen::Ref<Eigen::VectorXd> du) const;
  // y = G du (model, zero initial state) by the recursion; used by the observer (6.22).
  UpdateStatus apply_model(const Eigen::Ref<const Eigen::VectorXd>& du, Eigen::Ref<Eigen::VectorXd> y) const;

  // kDense only (std::logic_error otherwise): the learning matrix b (a G'G + gamma I)^-1 G'.
  const Eigen::MatrixXd& learning_matrix() const;

  // Update methods write into preallocated scratch: one object must not run two updates
  // at the same time from different threads.
 private:
  LiftedModel model_;  // structure only
  int horizon_;
  double gamma_, a_, b_;
  PredictiveIlcSolver solver_;
  Eigen::MatrixXd L_;        // kDense: b (a G'G + gamma I)^-1 G'
  std::optional<LqTracking> riccati_;  // kRiccati: mu = gamma / a
  mutable Eigen::VectorXd x_, xn_;     // scratch of apply_model
};

// Observer variant of Remark 6.2 (6.21)-(6.23). Stateful: keeps the estimate e_{i-1/i-1}
// and the previous trial's input. The first update (or after reset) has no prior and
// takes e_{0/0} = e_0; afterwards
//   e_{i/i-1} = e_{i-1/i-1} - G (u_i - u_{i-1})   (6.22)
//   e_{i/i}   = e_{i/i-1} + K (e_i - e_{i/i-1})    (6.23)
//   u_{i+1}   = u_i + b (a G'G + gamma I)^-1 G' e_{i/i}   (6.21)
// K = I gives (6.20) exactly. du uses the inputs passed in, so a clipped or edited input
// is tracked correctly. A status other than kOk leaves the observer's state unchanged.
class PredictiveIlcObserver {
 public:
  // K = filter_gain * I; filter_gain finite (0 < K <= 1 is the useful range).
  PredictiveIlcObserver(const LiftedModel& model, int horizon, double gamma, double filter_gain,
                        PredictiveIlcSolver solver = PredictiveIlcSolver::kDense);
  // Full gain matrix K (N m x N m).
  PredictiveIlcObserver(const LiftedModel& model, int horizon, double gamma, const Eigen::MatrixXd& filter_gain,
                        PredictiveIlcSolver solver = PredictiveIlcSolver::kDense);

  UpdateStatus update(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& error,
                      Eigen::Ref<Eigen::VectorXd> next);
  void reset() { has_prior_ = false; }
  bool has_prior() const { return has_prior_; }
  // What carries from one update to the next: e_{i/i} and u_i (meaningful with a prior).
  const Eigen::VectorXd& previous_input() const { return previous_u_; }
  // Puts the observer where another was after its last update (has_prior, e_{i/i}, u_i);
  // throws std::invalid_argument on vectors of other sizes.
  void restore(bool has_prior, const Eigen::VectorXd& error_estimate, const Eigen::VectorXd& previous_input);
  const Eigen::VectorXd& error_estimate() const { return estimate_; }  // e_{i/i} of the last update
  const PredictiveIlc& law() const { return law_; }

 private:
  PredictiveIlc law_;
  double k_scalar_;
  Eigen::MatrixXd k_matrix_;  // empty: scalar gain
  bool has_prior_ = false;
  Eigen::VectorXd estimate_, previous_u_, predicted_, candidate_, du_;
};

// ---- Theorem 6.1 ------------------------------------------------------------------------

// thesis (6.24): E = I - b G (a G'G + gamma I)^-1 G', the nominal closed loop e_{i+1} = E e_i.
Eigen::MatrixXd closed_loop_matrix(const Eigen::MatrixXd& G, int horizon, double gamma);
// With a model error ((6.26) with (6.20)): E = I - G_true L, L the law's learning matrix
// (kDense). Throws std::invalid_argument on a size mismatch.
Eigen::MatrixXd closed_loop_matrix(const Eigen::MatrixXd& G_true, const PredictiveIlc& law);
// Eigenvalues of any closed-loop matrix, and max |lambda|.
Eigen::VectorXcd closed_loop_eigenvalues(const Eigen::MatrixXd& E);
double spectral_radius(const Eigen::MatrixXd& E);
// Proof of Theorem 6.1: lambda_k(E) = 1 - (b/a) / (1 + (gamma/a) / sigma_k^2), sigma_k the
// singular values of G (sigma = 0, i.e. G not full row rank, gives lambda = 1). Ascending.
Eigen::VectorXd theorem_6_1_eigenvalues(const Eigen::MatrixXd& G, int horizon, double gamma);

// ---- Theorem 6.2 ------------------------------------------------------------------------

enum class MatrixNorm {
  kInfinity,  // the thesis' ||S|| = max row sum (section 6.2), as printed in (6.29)-(6.31)
  kSpectral,  // induced 2-norm: the one for which the Lyapunov step (6.32) holds as written
};
double matrix_norm(const Eigen::MatrixXd& M, MatrixNorm norm);

// thesis (6.28): P with E'PE - P = -I, for a symmetric E with spectral radius < 1 (the
// nominal E of (6.24) always is symmetric): P = V diag(1 / (1 - lambda^2)) V'.
// Throws std::invalid_argument if E is not symmetric (1e-9 relative) or rho(E) >= 1.
Eigen::MatrixXd lyapunov_solution(const Eigen::MatrixXd& E);

struct ModelErrorBound {
  double c = 0.0;          // (6.30) ||E'P|| ||H||, H = (a G'G + gamma I)^-1 G'
  double d = 0.0;          // (6.31) ||H||^2 ||P||
  double phi_lower = 0.0;  // (6.29) (-c - sqrt(c^2 + d)) / d  (negative: no constraint on a norm)
  double phi_upper = 0.0;  // (6.29) (-c + sqrt(c^2 + d)) / d: convergence if ||dG|| < phi_upper
  // The proof of (6.32) drops the factor b of the error equation (e_{i+1} = E e_i - b dG H e_i).
  // Keeping it, the same argument gives ||dG|| < phi_upper / b.
  double phi_upper_with_b = 0.0;
  double P_norm = 0.0;     // ||P|| in the chosen norm
};
// Evaluated for the nominal G the controller uses. Throws std::invalid_argument if G is
// empty, h < 1 or gamma <= 0.
ModelErrorBound theorem_6_2_bound(const Eigen::MatrixXd& G, int horizon, double gamma,
                                  MatrixNorm norm = MatrixNorm::kInfinity);

}  // namespace iterum::learning
