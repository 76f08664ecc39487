// The model-inverse learning filter L of the filtered ILC (learning/filtered_ilc.hpp), for an
// LTI nominal model G(z^-1) = z^-r B(z^-1) / A(z^-1) of relative degree r, applied over the
// recorded trial (non-causally, with the shift r), O(N) by filtering:
//  - minimum phase (every zero of B inside the unit circle): L = z^r A(z^-1) / B(z^-1), the
//    exact inverse: on the lifted window u(0..N-1) -> y(r..r+N-1), L G = I, so one trial
//    with the exact model and no Q learns the whole window;
//  - non-minimum phase (B = B_s B_u, B_u the zeros on or outside the unit circle): Tomizuka's
//    zero phase error tracking controller (ZPETC, ASME J. Dyn. Sys. Meas. Control 109, 1987):
//        L = z^r A(z^-1) B_u(z) / (B_s(z^-1) B_u(1)^2),
//    the stable part inverted, the unstable factor B_u(z^-1) replaced by its mirror B_u(z)
//    (anti-causal FIR over the trial): L G = B_u(e^{-jwh}) B_u(e^{jwh}) / B_u(1)^2 =
//    |B_u(e^{jwh})|^2 / B_u(1)^2, real (zero phase) and 1 at DC.
// The error is read from e(r) on (what u(0) reaches first); past the trial's end the last
// error sample is used, before e(r) zero (the plant at rest), as FilteredIlc does.
#pragma once

#include <complex>
#include <vector>

#include <Eigen/Core>

namespace iterum::learning {

class ModelInverseFilter {
 public:
  // A discrete model x+ = A x + B u, y = C x (D = 0: the sampling convention) of relative
  // degree r >= 1 (C A^{r-1} B its first non-zero Markov parameter). Throws
  // std::invalid_argument on sizes that do not fit, r < 1 or r beyond the model's order, or
  // a zero on the unit circle at z = 1 (B_u(1) = 0: no DC gain to normalise by).
  ModelInverseFilter(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& C,
                     int relative_degree);

  int relative_degree() const { return r_; }
  int unstable_zeros() const { return static_cast<int>(bu_.size()) - 1; }
  bool minimum_phase() const { return unstable_zeros() == 0; }
  double bu_at_one() const { return bu_at_one_; }  // B_u(1) (1 when minimum phase)
  // Coefficients in powers of z^-1, leading first: A (monic), B_s (B_s[0] = C A^{r-1} B when
  // minimum phase), B_u (monic: prod (1 - z_i z^-1)).
  const std::vector<double>& a() const { return a_; }
  const std::vector<double>& bs() const { return bs_; }
  const std::vector<double>& bu() const { return bu_; }

  // out[k] = (L e)[k], k = 0 .. N-1 (sizes equal, >= r + 1); does not allocate after the
  // first call with a given N.
  void apply(const Eigen::Ref<const Eigen::VectorXd>& e, Eigen::Ref<Eigen::VectorXd> out);
  // L(e^{jwh}).
  std::complex<double> response(double w_rad_s, double sample_time_s) const;

 private:
  int r_;
  std::vector<double> a_, bs_, bu_;
  double bu_at_one_ = 1.0;
  Eigen::VectorXd w_;  // A e shifted, then B_u(z) of it
};

}  // namespace iterum::learning
