// The Q-filter of a filtered ILC: a Butterworth low-pass run forward and backward over a
// whole trial (zero phase, magnitude |H|^2), as every practical ILC uses one (Bristow,
// Tharayil and Alleyne, IEEE CSM 2006; Longman 2000): without it the high frequencies,
// where |1 - L G| exceeds 1, grow after many trials.
//
// Design: the analogue Butterworth prototype of the given order, cutoff pre-warped, by the
// bilinear transform, as second-order sections (one first-order section for an odd order),
// each with unit gain at DC. Edges: the trial is extended at each end by an odd
// (point-symmetric) reflection of 3 x (2 x sections + 1) samples, and every section starts
// at its steady state for the first sample, forward and backward (the defaults of
// scipy.signal.sosfiltfilt): a constant passes exactly, a ramp almost, and the ends are
// not pulled towards zero. Pure: values in, values out; buffers sized once.
#pragma once

#include <complex>
#include <vector>

#include <Eigen/Core>

namespace iterum::learning {

struct SecondOrderSection {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0;  // numerator
  double a1 = 0.0, a2 = 0.0;            // denominator 1 + a1 z^-1 + a2 z^-2
};

class ZeroPhaseLowPass {
 public:
  // order 1..8; 0 < cutoff_hz < the Nyquist frequency 1 / (2 sample_time_s). Throws
  // std::invalid_argument otherwise.
  ZeroPhaseLowPass(int order, double cutoff_hz, double sample_time_s);

  int order() const { return order_; }
  double cutoff_hz() const { return cutoff_hz_; }
  const std::vector<SecondOrderSection>& sections() const { return sections_; }
  int edge_samples() const { return pad_; }  // of the odd reflection at each end

  // H(e^{j w h}) of one (forward) pass; the zero-phase filter is |H|^2, real and >= 0.
  std::complex<double> response(double w_rad_s) const;
  double zero_phase_gain(double w_rad_s) const { return std::norm(response(w_rad_s)); }

  // y = forward-backward filtered x. Any length >= 1 (shorter than the edge: the edge
  // shrinks to the signal's length - 1). y must not alias x. Allocates only when x is
  // longer than any signal before.
  void apply(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y);

 private:
  void pass(Eigen::Index n);  // filters work_[0..n) in place, forward

  int order_;
  double cutoff_hz_, h_;
  std::vector<SecondOrderSection> sections_;
  int pad_;
  Eigen::VectorXd work_;
};

}  // namespace iterum::learning
