// The frequency-domain convergence condition of a trial-to-trial law on long trials
// (Bristow, Tharayil and Alleyne, IEEE CSM 2006, section "Performance"; the analogue of
// IterativeLearningControl2.jl's ilc_theorem): the error at frequency w is multiplied per
// trial by f(w) = |Q(e^{jwh})| |1 - L(e^{jwh}) G(e^{jwh})|. When G is the symbol of a
// lower-triangular Toeplitz lifted map (an LTI loop from rest) and Q = 1, the lifted error
// map E is that Toeplitz matrix and ||E^k||_2 <= (sup_w f)^k exactly: sup f < 1 is
// monotonic convergence in the 2-norm for every trial length, and sup f^k bounds the
// growth of any error over k trials. With a zero-phase Q (not causal) it holds away from
// the trial's edges.
#pragma once

#include <complex>
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SVD>

namespace iterum::supervisor {

struct FrequencyPoint {
  double w_rad_s = 0.0;
  double factor = 0.0;      // |Q (1 - L G)|
  double unfiltered = 0.0;  // |1 - L G|, the law without its Q-filter
};

struct FrequencyCondition {
  double sup = 0.0;              // sup_w |Q (1 - L G)|
  double sup_w_rad_s = 0.0;      // where
  double unfiltered_sup = 0.0;   // sup_w |1 - L G|
  double band_low_rad_s = 0.0;   // the band where the factor exceeds 1 (0, 0: nowhere)
  double band_high_rad_s = 0.0;
  std::vector<FrequencyPoint> curve;  // 0 < w <= pi / h
};

using Response = std::function<std::complex<double>(double w_rad_s)>;
using Gain = std::function<double(double w_rad_s)>;

// G(e^{jwh}) of an impulse response g (g[j]: the output j samples after a unit input).
std::complex<double> impulse_response_symbol(const Eigen::VectorXd& g, double h, double w_rad_s);

// f(w) on `points` frequencies up to Nyquist. q may be empty (Q = 1).
FrequencyCondition frequency_condition(const Eigen::VectorXd& g, double h, const Response& l, const Gain& q,
                                       int points = 1024);

// Two coupled axes (a gantry, a cross-coupled law): u_{i+1} = Q u_i + K e_i with e_i = r - G u_i
// makes the trial-to-trial map of u the 2x2 symbol T(w) = Q(w) - K(w) G(w); its largest
// singular value is the factor f(w) (the 2-norm's gain at w, which bounds the growth over
// trials as |.| does for one axis). `unfiltered` is sigma_max(I - L G), the law without Q.
struct ImpulseMatrix {
  Eigen::VectorXd g[2][2];  // g[i][j]: output i, j samples... after a unit input on j (as g above)
};
using MatrixSymbol = std::function<Eigen::Matrix2cd(double w_rad_s)>;
FrequencyCondition mimo_frequency_condition(const ImpulseMatrix& g, double h, const MatrixSymbol& q,
                                            const MatrixSymbol& k, const MatrixSymbol& l, int points = 1024);

// The largest P-type gain K with sup_w |1 - K e^{jw lead h} G| < 1 (monotonic), or 0 when
// no gain is (the loop's phase passes ±90° where |G| is not negligible).
double largest_monotonic_gain(const Eigen::VectorXd& g, double h, int lead, int points = 1024);

// The highest cutoff (Hz) of an order-`order` zero-phase Butterworth Q that makes
// sup_w |Q (1 - L G)| < 1, or 0 when none below Nyquist does.
double largest_monotonic_q_cutoff_hz(const Eigen::VectorXd& g, double h, const Response& l, int order);

}  // namespace iterum::supervisor
