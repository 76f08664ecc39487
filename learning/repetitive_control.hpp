// Repetitive control for input-delay systems, thesis chapter 5: the RC law (5.3) with the
// time-shift block e^{-L̄s} of Figure 5.2, and Theorem 5.1's convergence figure (5.4).
//
// Cycles and samples follow the lifted description (5.5)-(5.7). The reference has period
// T samples (T = T_r / h); the plant is never reset, cycle i starts where cycle i-1 ended
// (x_i(0) = x_{i-1}(T)). Per cycle i, with global sample n = iT + k:
//     u_i = [u_i(0) .. u_i(T-1)]:  u_i[k] is held over [t_n, t_{n+1})            (5.7)
//     e_i = [e_i(1) .. e_i(T)]:    e_i[k] = x_d - x measured at t_{n+1}, i.e. the
//                                  sample that closes the interval of u_i[k]       (5.6)
// so e_i's last entry e_i(T) is measured at the first instant of cycle i+1, just before
// u_{i+1}(0) is applied: a per-period update at the boundary has every sample it needs.
//
// The law, exactly as (5.3) is written:
//     u_{i+1}(k) = u_{i-1}(k) + γ e_i(k - N̄ + 1),   k = 0 .. T-1,               (5.3)
// Note which cycles it reads: the input of cycle i+1 is built on the input of cycle i-1
// (two periods back), not of cycle i. That is what gives (5.13), e_{i+1} = (I - γM) e_{i-1},
// and its characteristic equation z² - (1 - γCG) = 0 (5.14): odd and even cycles form two
// interleaved learning sequences, each contracting by (1 - γCG) every two cycles, so the
// per-cycle root modulus is √|1 - γCG|.
// The error index runs over the concatenated (no-reset) time axis: e_i(j) for j <= 0 is
// cycle i-1's sample e_{i-1}(T + j) (q^{-T} e_i = e_{i-1} in (5.12)-(5.13)). With the shift
// of Theorem 5.1, N̄ = T - N (N the assumed input delay in samples),
//     e_i(k - N̄ + 1) = e_i(k + N + 1 - T) = e_{i-1}(k + N + 1)   for k + N + 1 <= T,
//                                          e_i(k + N + 1 - T)     otherwise,
// i.e. the error N + 1 samples after the input sample it corrects: the first output sample
// that input can move through the delay (the "e_i(t + N)" prediction of Remark 5.2 is
// replaced by waiting a period). N̄ = 0 is the usual RC (Figure 5.1), which reads
// e_i(k + 1) and ignores the delay. Any N̄ in [0, T] is accepted; the update then needs
// u_{i-1}, e_{i-1} and e_i only.
//
// The first cycles. (5.3) needs u_{i-1} and e_{i-1}, which do not exist for i = 0. The RC
// memory starts with u_{-1} = u_0 = the first cycle's input u_init (chosen by the caller:
// zero, or a feedforward guess; section 5.4's first-cycle figures imply the reference
// itself, see tests/repetitive_control_test.cpp), and e_{-1} = 0 (nothing was measured
// before t = 0: the shift block's delay line starts empty). So
//     u_0 = u_init,  u_1 = update(u_init, 0, e_0),  u_2 = update(u_0, e_0, e_1), ...
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>

#include "learning/p_type_ilc.hpp"  // UpdateStatus

namespace iterum::learning {

class RepetitiveControl {
 public:
  // gain γ (finite), period T >= 1 samples, time shift N̄ in [0, T] samples.
  RepetitiveControl(double gain, int period_samples, int time_shift_samples)
      : gain_(gain), period_(period_samples), shift_(time_shift_samples) {
    if (!std::isfinite(gain_)) throw std::invalid_argument("RepetitiveControl: gain must be finite");
    if (period_ < 1) throw std::invalid_argument("RepetitiveControl: period must be >= 1 sample");
    if (shift_ < 0 || shift_ > period_) {
      throw std::invalid_argument("RepetitiveControl: time shift N-bar must be in [0, T] samples");
    }
  }

  // Theorem 5.1: N̄ = T - N from the ASSUMED input delay N (samples, 0 <= N <= T).
  static RepetitiveControl delay_compensating(double gain, int period_samples, int assumed_delay_samples) {
    if (assumed_delay_samples < 0 || assumed_delay_samples > period_samples) {
      throw std::invalid_argument("RepetitiveControl: assumed delay must be in [0, T] samples");
    }
    return RepetitiveControl(gain, period_samples, period_samples - assumed_delay_samples);
  }

  // The usual RC of Figure 5.1 / section 5.4.1: N̄ = 0 (equivalently ΔL = T_r - L, (5.15)).
  static RepetitiveControl usual(double gain, int period_samples) { return RepetitiveControl(gain, period_samples, 0); }

  double gain() const { return gain_; }
  int period_samples() const { return period_; }
  int time_shift_samples() const { return shift_; }                 // N̄
  int assumed_delay_samples() const { return period_ - shift_; }    // N = T - N̄

  // (5.3): next_input = u_{i+1} from input_two_back = u_{i-1}, error_two_back = e_{i-1} and
  // error_last = e_i (layouts in the header comment; all of length T). error_two_back is read
  // only when N̄ >= 1. next_input may share storage with input_two_back (an in-place update
  // of a two-slot input memory); it must not alias an error vector. Allocation-free.
  UpdateStatus update(const Eigen::Ref<const Eigen::VectorXd>& input_two_back,
                      const Eigen::Ref<const Eigen::VectorXd>& error_two_back,
                      const Eigen::Ref<const Eigen::VectorXd>& error_last,
                      Eigen::Ref<Eigen::VectorXd> next_input) const {
    const Eigen::Index t = period_;
    if (input_two_back.size() != t || error_two_back.size() != t || error_last.size() != t || next_input.size() != t) {
      return UpdateStatus::kSizeMismatch;
    }
    if (!input_two_back.allFinite() || !error_last.allFinite() || (shift_ > 0 && !error_two_back.allFinite())) {
      return UpdateStatus::kNonFinite;
    }
    for (Eigen::Index k = 0; k < t; ++k) {
      // e_i(k - N̄ + 1) is entry k - N̄ of e_i; a negative entry is e_{i-1}(T + k - N̄ + 1).
      const Eigen::Index j = k - shift_;
      const double e = j >= 0 ? error_last[j] : error_two_back[t + j];
      next_input[k] = input_two_back[k] + gain_ * e;  // (5.3)
    }
    return UpdateStatus::kOk;
  }

 private:
  double gain_;
  int period_;
  int shift_;
};

// Theorem 5.1's figure |1 - γ CG| (5.4), with the time shift actually used. The law reads the
// error sample T - N̄ + 1 samples after the input sample u_{i-1}(k) it corrects (see above), so
// the coefficient that plays CG in (5.13)-(5.14) is the plant's Markov parameter
// g[T - N̄ + 1]: the true CG = C F^0 G = g[N + 1] when N̄ = T - N with the exact delay N;
// C F^{ΔN} G = g[N + ΔN + 1] when the delay is over-estimated by ΔN samples (5.20); and
// zero when it is under-estimated (the error read has not yet seen that input).
// markov[j] = response of the output j samples after a unit input (LtiPlant::markov_parameters
// of the TRUE plant, delay included). The roots of (5.14) have modulus sqrt of the result.
// Throws std::invalid_argument unless markov has more than T - N̄ + 1 entries.
// This is the theorem's lifted (finite-horizon, per-sample) figure. It says nothing about
// how fast a given reference is learned: for a sampled continuous plant CG = O(h^relative degree)
// and the figure is close to 1, while low-frequency errors can converge much faster (or, for
// the usual RC, the coupling between e_i and e_{i-1} can make them diverge).
inline double theorem_5_1_factor(double gain, const Eigen::Ref<const Eigen::VectorXd>& markov, int period_samples,
                                 int time_shift_samples) {
  if (period_samples < 1 || time_shift_samples < 0 || time_shift_samples > period_samples) {
    throw std::invalid_argument("theorem_5_1_factor: need T >= 1 and 0 <= N-bar <= T");
  }
  const Eigen::Index lag = static_cast<Eigen::Index>(period_samples) - time_shift_samples + 1;
  if (markov.size() <= lag) throw std::invalid_argument("theorem_5_1_factor: too few Markov parameters");
  return std::abs(1.0 - gain * markov[lag]);  // (5.4)
}

}  // namespace iterum::learning
