// Gradient ILC (IterativeLearningControl2.jl's GradientILC; Owens, "Iterative Learning
// Control", 2016, ch. 7): u_{i+1} = u_i + beta G^T e_i, the steepest descent of |e|^2 on
// the lifted plant G. G^T e is computed by the adjoint system run backwards in time,
// O(N n^2) for n states, never forming G: with g[m] = C A^{m-1} B the lifted window
// y(r..r+N-1) = G u(0..N-1) has G[k][j] = g[k - j + r], so
//   mu_j = C^T e_j + A^T mu_{j+1} (mu_N = 0),   (G^T e)_j = (A^{r-1} B)^T mu_j.
// Monotonic in the 2-norm for 0 < beta < 2 / sigma_max(G)^2 (|1 - beta |G(e^{jwh})|^2| < 1).
#pragma once

#include <Eigen/Core>

#include "learning/p_type_ilc.hpp"  // UpdateStatus

namespace iterum::learning {

class GradientIlc {
 public:
  // A discrete single-input single-output model x+ = A x + B u, y = C x (D = 0: the
  // sampling convention), relative degree r >= 1 (the first non-zero Markov parameter is
  // C A^{r-1} B), trial window of n_inputs samples. Throws std::invalid_argument on sizes
  // that do not fit, r < 1, a non-finite or non-positive beta.
  GradientIlc(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& C, int relative_degree,
              double beta, Eigen::Index n_inputs);

  // The same law on a lifted map known only by its Markov parameters g (g[j]: the output
  // j samples after a unit input; G[k][j] = g[k - j + r], zero past g's end), e.g. a feedback
  // loop's response to a reference offset: G^T e by correlation, O(N^2) per update.
  GradientIlc(const Eigen::VectorXd& markov, int relative_degree, double beta, Eigen::Index n_inputs);

  double beta() const { return beta_; }
  Eigen::Index size() const { return n_; }

  // out = G^T e (both of size()).
  UpdateStatus apply_transpose(const Eigen::Ref<const Eigen::VectorXd>& e, Eigen::Ref<Eigen::VectorXd> out);
  // next = u + beta G^T e. next must not alias e.
  UpdateStatus update(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& e,
                      Eigen::Ref<Eigen::VectorXd> next);

 private:
  Eigen::MatrixXd at_;   // A^T
  Eigen::VectorXd ct_;   // C^T
  Eigen::VectorXd br_;   // A^{r-1} B
  double beta_;
  Eigen::Index n_;
  Eigen::VectorXd mu_, scratch_;
  Eigen::VectorXd markov_;  // the Markov form: g[r..] (empty: the adjoint form above)
};

}  // namespace iterum::learning
