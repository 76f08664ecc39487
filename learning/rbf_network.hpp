// Gaussian radial basis function network over the trial time, thesis (3.1)-(3.6): the
// "remnant tracking error" model whose output x_RBF(t_r) is added to the reference,
// x'_d = x_d + x_RBF (RBF-only, Figure 3.2) or x_d + x_RBF + x_ILC (RBF-ILC, (3.9)).
//
// Choices where the thesis is silent or ambiguous:
//  * Number of centres. (3.1)/(3.3) sum j = 0..L (L + 1 weights), but section 3.4 says
//    "101 centers (i.e., L = 101) ... [0, 6] is split into 100 equal intervals". Here
//    L is the number of centres: c_j = j T_p / (L - 1), j = 0..L-1, spacing
//    d = T_p / (L - 1), both ends of [0, T_p] carry a centre. With L = 101, T_p = 6 s:
//    d = 60 ms and the rule of thumb sigma = d/sqrt(2) = 42.4 ms, the thesis' 0.042.
//  * Units. gamma is dimensionless and (3.3), (3.6) are linear in e and the weights, so
//    any consistent unit gives the same physical result: with e in µm the weights and
//    x_RBF come out in µm and are exactly 1e6 times the metre version. Only a mixed
//    choice (e in µm, x_RBF read as metres, or the reverse) changes the behaviour, by a
//    factor 1e6 either way, and neither is usable. The _m names below say metres, the
//    unit of the project's reference offsets; pass µm and read µm if you prefer.
//  * Distance. |t_r - c_j| is the plain distance on [0, T_p], not wrapped around the
//    period: the first and last centres are half Gaussians, as (3.3) is written.
//  * Truncation. phi_j is treated as 0 where |t_r - c_j| > truncation_spreads * sigma
//    (default 6 sigma: exp(-18) = 1.5e-8 of the peak), so a sample touches only the few
//    centres near it (9 for L = 101, sigma = 42 ms). Pass infinity for the full sum.
//  * The sampled basis. The per-sample methods use phi_j(k h) precomputed for every
//    sample k of a trial at construction; they do no allocation and no exp().
//
// Per-sample adaptation ((3.6) applied at every sample, in the loop) and per-trial
// adaptation (adapt_trial: (3.6) summed over a recorded trial, applied between trials)
// give the same weights for the same error record, because the increment of (3.6) does
// not depend on the weights; in closed loop they differ, because per-sample adaptation
// changes x_RBF while the trial runs. Note that either way the learning per unit time
// is gamma / h: the sampling time h is part of the learning rate. Section 3.4's figures
// imply per-sample adaptation (the error falls within the first cycle); applied once per
// trial, (3.6) has the per-trial gain gamma 2 pi sigma^2 / (h d), 6.9 at 2.5 kHz with the
// thesis' values, and diverges (tests/rbf_network_test.cpp).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "learning/p_type_ilc.hpp"  // UpdateStatus

namespace iterum::learning {

struct RbfParameters {
  int centres = 101;                // L, centres c_j = j T_p/(L-1), j = 0..L-1 (section 3.4)
  double period_s = 6.0;            // T_p
  double spread_s = 0.042;          // sigma (same for every centre), section 3.4
  double gain = 0.015;              // gamma of (3.6); the thesis asks 0 < gamma < 1
  double truncation_spreads = 6.0;  // phi_j = 0 beyond this many sigma from c_j
};

class RbfNetwork {
 public:
  // The network and its basis sampled at t_k = k * sample_time_s, k = 0..samples-1,
  // which must lie in [0, T_p + h/2]. Weights start at zero (section 3.5.1). Throws
  // std::invalid_argument on a malformed structure.
  RbfNetwork(const RbfParameters& p, double sample_time_s, Eigen::Index samples_per_trial)
      : p_(p), h_(sample_time_s), n_(samples_per_trial) {
    auto fail = [](const std::string& what) { throw std::invalid_argument("RbfNetwork: " + what); };
    if (p_.centres < 2) fail("need at least 2 centres");
    if (!(p_.period_s > 0.0) || !std::isfinite(p_.period_s)) fail("period must be positive and finite");
    if (!(p_.spread_s > 0.0) || !std::isfinite(p_.spread_s)) fail("spread must be positive and finite");
    if (!(p_.gain >= 0.0) || !std::isfinite(p_.gain)) fail("gain must be finite and >= 0");
    if (!(p_.truncation_spreads > 0.0)) fail("truncation must be > 0 spreads (infinity: none)");
    if (!(h_ > 0.0) || !std::isfinite(h_)) fail("sample time must be positive and finite");
    if (n_ < 1) fail("need at least one sample per trial");
    // The last sample may sit up to h/2 past T_p, as on the project's grid N = round(T_p / h).
    if (static_cast<double>(n_ - 1) * h_ > (p_.period_s + 0.5 * h_) * (1.0 + 1e-12)) {
      fail("the trial's samples run past T_p + h/2");
    }
    d_ = p_.period_s / (p_.centres - 1);
    inv_two_var_ = 1.0 / (2.0 * p_.spread_s * p_.spread_s);
    cutoff_s_ = p_.truncation_spreads * p_.spread_s;
    weights_.setZero(p_.centres);

    // Window width: the most centres any sample touches.
    int lo = 0, hi = 0;
    width_ = 1;
    for (Eigen::Index k = 0; k < n_; ++k) {
      window(time_s(k), lo, hi);
      width_ = std::max(width_, hi - lo + 1);
    }
    first_.resize(n_);
    basis_.setZero(width_, n_);  // column k: phi_j(t_k), j = first_[k] .. first_[k] + width_ - 1
    for (Eigen::Index k = 0; k < n_; ++k) {
      const double t = time_s(k);
      window(t, lo, hi);
      const int first = std::min(lo, p_.centres - width_);  // keep the column inside 0..L-1
      first_[k] = first;
      for (int j = lo; j <= hi; ++j) basis_(j - first, k) = basis(j, t);  // zeros elsewhere
    }
  }

  // d / sqrt(2), the rule of thumb of section 3.2.1 [67], d the centre spacing.
  static double rule_of_thumb_spread_s(int centres, double period_s) {
    return period_s / (centres - 1) / std::sqrt(2.0);
  }

  int centres() const { return p_.centres; }
  double centre_s(int j) const { return j * d_; }
  double spacing_s() const { return d_; }
  double spread_s() const { return p_.spread_s; }
  double gain() const { return p_.gain; }
  double sample_time_s() const { return h_; }
  Eigen::Index samples_per_trial() const { return n_; }
  int centres_per_sample() const { return width_; }  // columns of the precomputed basis

  // phi_j(t_r) = exp(-|t_r - c_j|^2 / (2 sigma^2)), the Gaussian of (3.3), untruncated.
  double basis(int j, double t_r_s) const {
    const double r = t_r_s - centre_s(j);
    return std::exp(-r * r * inv_two_var_);
  }

  const Eigen::VectorXd& weights() const { return weights_; }
  void reset_weights() { weights_.setZero(); }
  UpdateStatus set_weights(const Eigen::Ref<const Eigen::VectorXd>& w) {
    if (w.size() != weights_.size()) return UpdateStatus::kSizeMismatch;
    if (!w.allFinite()) return UpdateStatus::kNonFinite;
    weights_ = w;
    return UpdateStatus::kOk;
  }

  // --- at any trial time t_r (computes the few exp() it needs; no allocation) ---

  // thesis (3.3): x_RBF(t_r) = sum_j w_j phi_j(t_r)
  double output_m(double t_r_s) const {
    int lo = 0, hi = -1;
    window(t_r_s, lo, hi);
    double x = 0.0;
    for (int j = lo; j <= hi; ++j) x += weights_[j] * basis(j, t_r_s);
    return x;
  }

  // thesis (3.6): w_j <- w_j + gamma e(t) phi_j(t_r). Non-finite e: weights untouched.
  UpdateStatus adapt(double t_r_s, double error_m) {
    if (!std::isfinite(error_m) || !std::isfinite(t_r_s)) return UpdateStatus::kNonFinite;
    int lo = 0, hi = -1;
    window(t_r_s, lo, hi);
    const double ge = p_.gain * error_m;
    for (int j = lo; j <= hi; ++j) weights_[j] += ge * basis(j, t_r_s);
    return UpdateStatus::kOk;
  }

  // --- at sample k of the trial, from the precomputed basis (no exp(), no allocation) ---

  // thesis (3.3) at t_r = k h; quiet NaN when k is outside the trial, so a wrong index
  // cannot pass unnoticed into a reference. Equals output_m(k * h) bit for bit.
  double output_at_sample_m(Eigen::Index k) const {
    if (k < 0 || k >= n_) return std::numeric_limits<double>::quiet_NaN();
    const int first = first_[k];
    double x = 0.0;
    for (int c = 0; c < width_; ++c) x += weights_[first + c] * basis_(c, k);
    return x;
  }

  // thesis (3.6) at t_r = k h, with e(t) the tracking error of that sample.
  UpdateStatus adapt_at_sample(Eigen::Index k, double error_m) {
    if (k < 0 || k >= n_) return UpdateStatus::kSizeMismatch;
    if (!std::isfinite(error_m)) return UpdateStatus::kNonFinite;
    const int first = first_[k];
    const double ge = p_.gain * error_m;
    for (int c = 0; c < width_; ++c) weights_[first + c] += ge * basis_(c, k);
    return UpdateStatus::kOk;
  }

  // --- whole trials ---

  // x_RBF at every sample of the trial into out (size samples_per_trial()).
  UpdateStatus output_trial_m(Eigen::Ref<Eigen::VectorXd> out) const {
    if (out.size() != n_) return UpdateStatus::kSizeMismatch;
    for (Eigen::Index k = 0; k < n_; ++k) out[k] = output_at_sample_m(k);
    return UpdateStatus::kOk;
  }

  // Per-trial (batch) adaptation: (3.6) applied for every sample of a recorded trial,
  // in sample order, w_j <- w_j + gamma sum_k e_k phi_j(t_k). Identical to calling
  // adapt_at_sample(k, e_k) for k = 0..N. All or nothing: on a bad record the weights
  // are untouched.
  UpdateStatus adapt_trial(const Eigen::Ref<const Eigen::VectorXd>& error_m) {
    if (error_m.size() != n_) return UpdateStatus::kSizeMismatch;
    if (!error_m.allFinite()) return UpdateStatus::kNonFinite;
    for (Eigen::Index k = 0; k < n_; ++k) adapt_at_sample(k, error_m[k]);
    return UpdateStatus::kOk;
  }

 private:
  double time_s(Eigen::Index k) const { return static_cast<double>(k) * h_; }

  // Centres within the truncation radius of t: lo..hi (empty when hi < lo).
  void window(double t, int& lo, int& hi) const {
    const double last = p_.centres - 1.0;
    const double a = std::max(0.0, std::ceil((t - cutoff_s_) / d_));
    const double b = std::min(last, std::floor((t + cutoff_s_) / d_));
    if (!(a <= b)) {  // also catches NaN
      lo = 0;
      hi = -1;
      return;
    }
    lo = static_cast<int>(a);
    hi = static_cast<int>(b);
  }

  RbfParameters p_;
  double h_;
  Eigen::Index n_;
  double d_ = 0.0;
  double inv_two_var_ = 0.0;
  double cutoff_s_ = 0.0;
  int width_ = 1;
  Eigen::VectorXd weights_;
  Eigen::VectorXi first_;
  Eigen::MatrixXd basis_;
};

}  // namespace iterum::learning
