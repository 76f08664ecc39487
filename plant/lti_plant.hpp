// SISO linear time-invariant plant with an input delay, thesis (5.1)-(5.2) and (5.16):
//     χ̇(t) = A χ(t) + B u(t - L),   x(t) = C χ(t) (+ D u(t - L)),
// sampled exactly: the input is held over each sample interval (zero-order hold) and the
// state is advanced with the matrix exponential of the augmented generator [A B; 0 0],
// computed once in the constructor (F = e^{Ah}, G = ∫₀ʰ e^{Aσ} dσ B of (5.2)).
//
// Input delay L = d h + τ, d whole samples, 0 ≤ τ < h:
//   - τ = 0 (a whole number of samples, within 1e-9 relative): a FIFO of d past inputs,
//     u(k - N) of (5.2) with N = d.
//   - τ > 0: the standard split zero-order hold (modified z-transform). Over
//     [t_k, t_k + τ) the plant still sees u_{k-d-1}, over [t_k + τ, t_{k+1}) u_{k-d}, so
//         x_{k+1} = Ad x_k + Bd u_{k-d} + Bd_fraction u_{k-d-1},
//         Bd = ∫₀^{h-τ} e^{Aσ} dσ B,  Bd_fraction = e^{A(h-τ)} ∫₀^τ e^{Aσ} dσ B.
//     This is exact, not an approximation; Bd + Bd_fraction is the undelayed G.
//
// Sampling convention: y_k is measured at t_k = k h BEFORE u_k is applied, i.e. it is the
// left limit y(t_k⁻). step(u_k) then holds u_k over [t_k, t_{k+1}). The full discrete model:
//     x_{k+1} = Ad x_k + Bd (u_{k-d} + w_k) + Bd_fraction (u_{k-d-1} + w_k)
//     y_k     = Cd x_k + Dd (u_{k-1-d} + w_{k-1}) + d(t_k) + v_k
// with w the input disturbance (at the plant input, after the delay, held over a sample),
// d the additive output disturbance and v ~ N(0, σ²) the measurement noise. For a
// strictly proper plant (D = 0, every plant of the thesis) y_k = Cd x_k + d + v exactly.
// For a biproper plant the D term reads the input held over the interval that just ended,
// so the output never depends on the input about to be chosen (no algebraic loop).
//
// Inputs before the first step() after a reset are zero (the plant was at rest at its
// input), and the sample counter k restarts at 0, so sampled disturbances restart too.
// The noise generator is NOT reseeded by reset(): successive trials see fresh noise, and a
// plant built with the same seed and driven the same way reproduces every sample. Call
// seed_noise() to restart the noise stream. The Gaussian samples come from Box-Muller on
// the raw std::mt19937_64 output (two draws per sample), not std::normal_distribution,
// whose algorithm differs between standard libraries: the same seed gives the same noise
// everywhere.
//
// step() and output() never allocate: every buffer is sized in the constructor.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

namespace iterum::plant {

// G(s) = (b0 s^m + ... + bm) / (a0 s^n + ... + an): coefficients, highest power first.
struct TransferFunction {
  std::vector<double> numerator;
  std::vector<double> denominator;
};

// Continuous (ẋ = A x + B u, y = C x + D u) or, from delay_free_realisation(), discrete
// (x_{k+1} = A x_k + B u_k, y_k = C x_k + D u_k).
struct StateSpace {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  double D = 0.0;
};

// Controllable canonical realisation of a proper transfer function. Throws
// std::invalid_argument on an empty or zero-leading denominator, a static gain (degree 0),
// an improper or all-zero numerator, or non-finite coefficients.
StateSpace to_state_space(const TransferFunction& tf);

// gain / prod(s - p) with no zeros, as a cascade of first-order sections (real poles) and
// second-order sections (a complex pair given by one member): well scaled where the
// companion form of a high-gain plant such as (6.45) has coefficients of 1e11.
struct PolePair {
  double real = 0.0;
  double imag = 0.0;  // 0: a real pole
};
StateSpace cascade_state_space(double gain, const std::vector<PolePair>& poles);

// A signal added to the plant, sample k at t_k = k h (k counted from the last reset):
// of_time(t_k) if set, else samples[k] (zero past the end, or cyclic if periodic), else 0.
// of_time must not allocate if step() is to stay allocation-free.
struct SampledSignal {
  std::function<double(double time_s)> of_time;
  Eigen::VectorXd samples;
  bool periodic = false;

  bool empty() const { return !of_time && samples.size() == 0; }
  double at(std::int64_t k, double time_s) const;
};

struct LtiPlantOptions {
  double input_delay_s = 0.0;           // L of (5.1), >= 0
  double measurement_noise_std = 0.0;   // σ of v_k, in output units, >= 0
  std::uint64_t noise_seed = 0;         // seeds the plant's own std::mt19937_64
  SampledSignal output_disturbance;     // d(t), added to y
  SampledSignal input_disturbance;      // w(t), added at the plant input after the delay
};

class LtiPlant {
 public:
  // Throw std::invalid_argument on inconsistent sizes, non-finite entries, a non-positive
  // sample time, a negative delay or noise level, or a discretisation that is not finite.
  LtiPlant(const StateSpace& continuous, double sample_time_s, LtiPlantOptions options = {});
  LtiPlant(const TransferFunction& continuous, double sample_time_s, LtiPlantOptions options = {});

  void reset();                                             // x_0 = 0
  void reset(const Eigen::Ref<const Eigen::VectorXd>& x0);  // throws on a size mismatch
  void seed_noise(std::uint64_t seed);  // restart the noise stream (redraws v at the current k)

  // Hold u_k over [t_k, t_{k+1}) and advance to t_{k+1}. The caller passes finite values.
  void step(double u);

  double output() const { return output_noise_free() + measurement_offset_; }  // y_k, measured
  double output_noise_free() const;  // Cd x_k + Dd (u_{k-1-d} + w_{k-1}): no d(t), no v

  // Markov parameters of the delayed discrete plant: g[j] = response of y_{k+j} to a unit
  // input u_k from rest, j = 0 .. g.size()-1 (g[j] = 0 for j <= d; g[d+1] = Cd Bd + Dd, which
  // is CG of (5.4) for an integer delay). The lifted matrix of (5.9)-(5.10) is Toeplitz in g.
  void markov_parameters(Eigen::Ref<Eigen::VectorXd> g) const;

  // The same discrete plant (noise and disturbances aside) as one delay-free discrete state
  // space, the input FIFO as extra states: z_k = [x_k; u_{k-1}; ...; u_{k-d-1}] (n + d + 1
  // states), z_{k+1} = A z_k + B u_k, y_k = C z_k (D = 0 by the sampling convention). For
  // lifted models (relative degree d + 1) and convergence checks. Allocates; not per sample.
  StateSpace delay_free_realisation() const;

  // Discrete model (see the header comment).
  const Eigen::MatrixXd& Ad() const { return ad_; }                    // F = e^{Ah}
  const Eigen::VectorXd& Bd() const { return bd_; }                    // G (integer delay), acts on u_{k-d}
  const Eigen::VectorXd& Bd_fraction() const { return bd_fraction_; }  // acts on u_{k-d-1}; 0 if τ = 0
  const Eigen::RowVectorXd& Cd() const { return cd_; }                 // C
  double Dd() const { return dd_; }                                    // D, acts on u_{k-1-d}
  int delay_samples() const { return delay_samples_; }                 // d = floor(L / h)
  double fractional_delay_s() const { return fractional_delay_s_; }    // τ = L - d h, 0 if whole
  bool delay_is_whole_samples() const { return fractional_delay_s_ == 0.0; }

  const StateSpace& continuous() const { return continuous_; }
  double sample_time_s() const { return sample_time_s_; }
  double input_delay_s() const { return options_.input_delay_s; }
  Eigen::Index order() const { return ad_.rows(); }
  const Eigen::VectorXd& state() const { return x_; }
  std::int64_t sample_index() const { return k_; }
  double time_s() const { return static_cast<double>(k_) * sample_time_s_; }

 private:
  double past_input(std::size_t samples_back) const;  // u_{k-j}, j <= d + 1
  void refresh_measurement_offset();                   // d(t_k) + v_k

  StateSpace continuous_;
  double sample_time_s_;
  LtiPlantOptions options_;
  Eigen::MatrixXd ad_;
  Eigen::VectorXd bd_, bd_fraction_;
  Eigen::RowVectorXd cd_;
  double dd_ = 0.0;
  int delay_samples_ = 0;
  double fractional_delay_s_ = 0.0;

  Eigen::VectorXd x_, x_next_;
  std::vector<double> history_;  // ring of u_k .. u_{k-d-1}
  std::size_t head_ = 0;         // where u_k goes
  double held_input_ = 0.0;      // u_{k-1-d} + w_{k-1}: plant input just before t_k
  double measurement_offset_ = 0.0;
  std::int64_t k_ = 0;
  double standard_gaussian();  // Box-Muller on two raw draws

  std::mt19937_64 rng_;
};

}  // namespace iterum::plant
