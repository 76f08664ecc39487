// Lifted (super-vector) model of one trial, thesis (6.1)-(6.3): y_i = G u_i + G0 x_i(0).
// Pure model: values in, values out; no I/O, no clocks.
//
// Time window. A trial applies N inputs u(0), ..., u(N-1). With relative degree r (the
// first k >= 0 whose Markov parameter is non-zero: D for k = 0, C A^(k-1) B for k >= 1)
// the output y(t + r) is the first one u(t) moves, so the lifted output is the shifted
// window
//     y = [y(r); y(r+1); ...; y(r+N-1)],   u = [u(0); ...; u(N-1)],
// and G is lower block-triangular with the first non-zero Markov parameter on its block
// diagonal (invertible for SISO). For r = 1 this is exactly (6.3): y(1..N) against
// u(0..N-1), diagonal C(t+1) B(t). Outputs y(0..r-1) are free response only and are
// outside the window; a simulation must run to t = r + N - 1 to fill it.
//
// Internally the model is kept as the shifted per-sample system
//     x(t+1) = A(t) x(t) + B(t) u(t),   z(t) := y(t+r) = Cs(t) x(t) + Ds(t) u(t),
// with Cs(t) = C(t+r) A(t+r-1)...A(t) and Ds(t) = C(t+r) A(t+r-1)...A(t+1) B(t)
// (LTI: Cs = C A^r, Ds = C A^(r-1) B, or C and D when r = 0). Its lifted map is G, so G u
// and G0 x0 can also be evaluated in O(N n^2) without forming G, and the structured
// (Riccati) form of the predictive ILC works from it.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace iterum::learning {

struct LiftedModelOptions {
  // -1: detect (LTI only). Otherwise the shift to use; the constructor checks that every
  // lower-order Markov parameter vanishes (to markov_tolerance) and throws if not.
  int relative_degree = -1;
  // A Markov parameter counts as zero when its largest entry is below this times the
  // largest entry of the first n + 1 Markov parameters (LTI) / of Ds over the trial (LTV).
  double markov_tolerance = 1e-10;
  // Form the dense G (N m x N p doubles: 1.8 GB at N = 15000). Off: only the per-sample
  // system is kept (enough for simulate() and the structured predictive ILC).
  bool build_dense = true;
};

class LiftedModel {
 public:
  // LTI (A, B, C, D) discrete model: n states, p inputs, m outputs; trial of N inputs.
  // Throws std::invalid_argument on inconsistent sizes, non-finite entries, N < 1, or a
  // model whose first n + 1 Markov parameters all vanish (no input reaches the output).
  static LiftedModel time_invariant(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                                    const Eigen::MatrixXd& D, int trial_samples, const LiftedModelOptions& options = {});

  // Time-varying model (6.1)-(6.2) (no feedthrough): A[t], B[t], C[t] for t = 0..N+r-1,
  // each list exactly N + r long (entries the window never reaches are ignored).
  // options.relative_degree must be >= 1 (default -1 means 1, as in (6.3)).
  static LiftedModel time_varying(const std::vector<Eigen::MatrixXd>& A, const std::vector<Eigen::MatrixXd>& B,
                                  const std::vector<Eigen::MatrixXd>& C, int trial_samples,
                                  const LiftedModelOptions& options = {});

  int trial_samples() const { return n_samples_; }  // N
  int relative_degree() const { return relative_degree_; }  // r
  int states() const { return n_states_; }
  int inputs() const { return n_inputs_; }
  int outputs() const { return n_outputs_; }
  Eigen::Index lifted_inputs() const { return Eigen::Index{n_samples_} * n_inputs_; }    // N p
  Eigen::Index lifted_outputs() const { return Eigen::Index{n_samples_} * n_outputs_; }  // N m
  bool is_time_invariant() const { return time_invariant_; }
  bool has_dense() const { return G_.size() > 0; }

  // thesis (6.3): G (N m x N p). Throws std::logic_error if built with build_dense = false.
  const Eigen::MatrixXd& G() const;
  // thesis (6.3): G0 (N m x n), the free response of x(0) over the window.
  const Eigen::MatrixXd& G0() const { return G0_; }
  // LTI only: Markov parameters h_0 = D, h_k = C A^(k-1) B for k = 0..N+r-1, stacked
  // vertically (m rows each); G's block (i, j) is h_(r+i-j).
  const Eigen::MatrixXd& markov_parameters() const { return markov_; }

  // The shifted per-sample system (see top); t in [0, N-1].
  const Eigen::MatrixXd& A(int t) const { return A_[index(t)]; }
  const Eigen::MatrixXd& B(int t) const { return B_[index(t)]; }
  const Eigen::MatrixXd& shifted_C(int t) const { return Cs_[index(t)]; }
  const Eigen::MatrixXd& shifted_D(int t) const { return Ds_[index(t)]; }

  // A copy without the dense G (the per-sample system, G0 and Markov parameters only).
  LiftedModel structure_only() const;

  // y = G u + G0 x0 by the recursion (never forms G). Allocates: not for update paths.
  // Throws std::invalid_argument on a size mismatch.
  Eigen::VectorXd simulate(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& x0) const;

 private:
  LiftedModel() = default;
  std::size_t index(int t) const { return time_invariant_ ? 0 : static_cast<std::size_t>(t); }
  void build_G0();
  void build_dense_G();

  int n_samples_ = 0, relative_degree_ = 0, n_states_ = 0, n_inputs_ = 0, n_outputs_ = 0;
  bool time_invariant_ = true;
  std::vector<Eigen::MatrixXd> A_, B_, Cs_, Ds_;  // one entry (LTI) or N entries (LTV)
  Eigen::MatrixXd G_, G0_, markov_;
};

// The relative degree of Markov parameters g (g[j]: the output j samples after a unit
// input): the first j with |g[j]| above 1e-12 of the largest; g.size() when none is.
inline int relative_degree_of(const Eigen::Ref<const Eigen::VectorXd>& g) {
  const double peak = g.size() ? g.cwiseAbs().maxCoeff() : 0.0;
  int r = 0;
  while (r < g.size() && std::abs(g[r]) <= 1e-12 * peak) ++r;
  return r;
}

// A discrete realisation x+ = A x + B u, y = C x of Markov parameters g (g[0] = 0 = D,
// g[k] = C A^{k-1} B), by Ho and Kalman's method (1966; the eigensystem realisation of Juang
// and Pappa, 1985): the SVD of the m x m Hankel matrix of g[1..2m-1] gives the order n (the
// singular values above 1e-10 of the largest) and A, B, C from its shifted twin. Used where
// only an impulse response is known (a motor loop's linear part under its PID), so that an
// O(N n^2) law can run on it. ok is false (and why says why) when g[0] is not zero, the
// response is too short, or the realisation's own Markov parameters miss g anywhere in
// the trial by more than 1e-9 of its peak: then the loop has no low-order model to use.
struct MarkovRealisation {
  bool ok = false;
  std::string why;
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
};
MarkovRealisation realise_markov(const Eigen::Ref<const Eigen::VectorXd>& g, int hankel_size = 40);

}  // namespace iterum::learning
