#include "plant/lti_plant.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace iterum::plant {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("LtiPlant: " + what); }

bool all_finite(const std::vector<double>& v) {
  for (double c : v) {
    if (!std::isfinite(c)) return false;
  }
  return true;
}

// exp([A B; 0 0] t) = [Φ(t) Γ(t); 0 1], Φ(t) = e^{At}, Γ(t) = ∫₀ᵗ e^{Aσ} dσ B.
struct HoldDiscretisation {
  Eigen::MatrixXd phi;
  Eigen::VectorXd gamma;
};

HoldDiscretisation zero_order_hold(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double t_s) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n + 1, n + 1);
  m.topLeftCorner(n, n) = a * t_s;
  m.topRightCorner(n, 1) = b * t_s;
  const Eigen::MatrixXd e = m.exp();
  return {e.topLeftCorner(n, n), e.topRightCorner(n, 1)};
}

}  // namespace

double SampledSignal::at(std::int64_t k, double time_s) const {
  if (of_time) return of_time(time_s);
  const std::int64_t n = static_cast<std::int64_t>(samples.size());
  if (n == 0 || k < 0) return 0.0;
  if (periodic) return samples[static_cast<Eigen::Index>(k % n)];
  return k < n ? samples[static_cast<Eigen::Index>(k)] : 0.0;
}

StateSpace cascade_state_space(double gain, const std::vector<PolePair>& poles) {
  if (poles.empty()) fail("a cascade needs at least one pole");
  if (!std::isfinite(gain) || gain == 0.0) fail("gain must be finite and non-zero");
  Eigen::Index n = 0;
  for (const auto& p : poles) {
    if (!std::isfinite(p.real) || !std::isfinite(p.imag)) fail("poles must be finite");
    n += p.imag == 0.0 ? 1 : 2;
  }
  StateSpace ss;
  ss.A = Eigen::MatrixXd::Zero(n, n);
  ss.B = Eigen::VectorXd::Zero(n);
  ss.C = Eigen::RowVectorXd::Zero(n);
  Eigen::Index at = 0, previous_output = -1;  // state that carries the previous section's output
  for (const auto& p : poles) {
    const Eigen::Index input_row = p.imag == 0.0 ? at : at + 1;
    if (previous_output < 0) {
      ss.B[input_row] = 1.0;
    } else {
      ss.A(input_row, previous_output) = 1.0;
    }
    if (p.imag == 0.0) {  // x' = p x + in, out = x
      ss.A(at, at) = p.real;
      previous_output = at;
      at += 1;
    } else {  // x1' = x2, x2' = -(re^2 + im^2) x1 + 2 re x2 + in, out = x1
      ss.A(at, at + 1) = 1.0;
      ss.A(at + 1, at) = -(p.real * p.real + p.imag * p.imag);
      ss.A(at + 1, at + 1) = 2.0 * p.real;
      previous_output = at;
      at += 2;
    }
  }
  ss.C[previous_output] = gain;
  return ss;
}

StateSpace to_state_space(const TransferFunction& tf) {
  if (tf.denominator.empty()) fail("denominator must not be empty");
  if (!all_finite(tf.denominator) || !all_finite(tf.numerator)) fail("coefficients must be finite");
  if (tf.denominator.front() == 0.0) fail("leading denominator coefficient must be non-zero");
  const std::size_t n = tf.denominator.size() - 1;  // order
  if (n == 0) fail("denominator of degree 0 is a static gain, not a dynamic plant");
  std::size_t first = 0;  // strip leading zeros of the numerator
  while (first < tf.numerator.size() && tf.numerator[first] == 0.0) ++first;
  if (first == tf.numerator.size()) fail("numerator must not be empty or all zero");
  const std::size_t m = tf.numerator.size() - 1 - first;  // numerator degree
  if (m > n) fail("improper transfer function (numerator degree > denominator degree)");

  // Normalise to a monic denominator: s^n + a1 s^{n-1} + ... + an, numerator padded to n+1.
  const double a0 = tf.denominator.front();
  std::vector<double> a(n + 1), b(n + 1, 0.0);
  for (std::size_t i = 0; i <= n; ++i) a[i] = tf.denominator[i] / a0;
  for (std::size_t i = 0; i <= m; ++i) b[n - m + i] = tf.numerator[first + i] / a0;

  // Controllable canonical form: χ1 is the highest derivative of the partial state.
  const auto ni = static_cast<Eigen::Index>(n);
  StateSpace ss;
  ss.A = Eigen::MatrixXd::Zero(ni, ni);
  ss.B = Eigen::VectorXd::Zero(ni);
  ss.C = Eigen::RowVectorXd::Zero(ni);
  for (Eigen::Index j = 0; j < ni; ++j) ss.A(0, j) = -a[static_cast<std::size_t>(j) + 1];
  for (Eigen::Index i = 1; i < ni; ++i) ss.A(i, i - 1) = 1.0;
  ss.B(0) = 1.0;
  ss.D = b[0];
  for (Eigen::Index j = 0; j < ni; ++j) {
    const auto sj = static_cast<std::size_t>(j) + 1;
    ss.C(j) = b[sj] - a[sj] * b[0];
  }
  return ss;
}

LtiPlant::LtiPlant(const TransferFunction& continuous, double sample_time_s, LtiPlantOptions options)
    : LtiPlant(to_state_space(continuous), sample_time_s, std::move(options)) {}

LtiPlant::LtiPlant(const StateSpace& continuous, double sample_time_s, LtiPlantOptions options)
    : continuous_(continuous), sample_time_s_(sample_time_s), options_(std::move(options)),
      rng_(options_.noise_seed) {
  const Eigen::Index n = continuous_.A.rows();
  if (n < 1) fail("state dimension must be >= 1");
  if (continuous_.A.cols() != n) fail("A must be square");
  if (continuous_.B.size() != n) fail("B must have as many rows as A");
  if (continuous_.C.size() != n) fail("C must have as many columns as A");
  if (!continuous_.A.allFinite() || !continuous_.B.allFinite() || !continuous_.C.allFinite() ||
      !std::isfinite(continuous_.D)) {
    fail("A, B, C, D must be finite");
  }
  if (!(sample_time_s_ > 0.0) || !std::isfinite(sample_time_s_)) fail("sample time must be positive and finite");
  const double delay = options_.input_delay_s;
  if (!(delay >= 0.0) || !std::isfinite(delay)) fail("input delay must be >= 0 and finite");
  const double sigma = options_.measurement_noise_std;
  if (!(sigma >= 0.0) || !std::isfinite(sigma)) fail("measurement noise std must be >= 0 and finite");
  if (options_.output_disturbance.samples.size() > 0 && !options_.output_disturbance.samples.allFinite()) {
    fail("output disturbance samples must be finite");
  }
  if (options_.input_disturbance.samples.size() > 0 && !options_.input_disturbance.samples.allFinite()) {
    fail("input disturbance samples must be finite");
  }

  // L = d h + τ. A delay within 1e-9 (relative) of a whole number of samples is whole, so
  // that 2.8 s / 0.01 s = 279.99999999999997 is 280 samples, not 279 plus a fraction.
  const double ratio = delay / sample_time_s_;
  if (ratio > 1e8) fail("input delay is more than 1e8 samples");
  const double nearest = std::round(ratio);
  if (std::abs(ratio - nearest) <= 1e-9 * std::max(1.0, ratio)) {
    delay_samples_ = static_cast<int>(nearest);
    fractional_delay_s_ = 0.0;
  } else {
    delay_samples_ = static_cast<int>(std::floor(ratio));
    fractional_delay_s_ = delay - delay_samples_ * sample_time_s_;
  }

  if (fractional_delay_s_ == 0.0) {
    const HoldDiscretisation full = zero_order_hold(continuous_.A, continuous_.B, sample_time_s_);  // (5.2)
    ad_ = full.phi;
    bd_ = full.gamma;
    bd_fraction_ = Eigen::VectorXd::Zero(n);
  } else {
    const double tau = fractional_delay_s_;
    const HoldDiscretisation full = zero_order_hold(continuous_.A, continuous_.B, sample_time_s_);
    const HoldDiscretisation late = zero_order_hold(continuous_.A, continuous_.B, sample_time_s_ - tau);
    const HoldDiscretisation early = zero_order_hold(continuous_.A, continuous_.B, tau);
    ad_ = full.phi;
    bd_ = late.gamma;                      // u_{k-d} over the last h - τ of the interval
    bd_fraction_ = late.phi * early.gamma;  // u_{k-d-1} over the first τ, then propagated
  }
  cd_ = continuous_.C;
  dd_ = continuous_.D;
  if (!ad_.allFinite() || !bd_.allFinite() || !bd_fraction_.allFinite()) fail("discretisation is not finite");

  x_ = Eigen::VectorXd::Zero(n);
  x_next_ = Eigen::VectorXd::Zero(n);
  history_.assign(static_cast<std::size_t>(delay_samples_) + 2, 0.0);
  reset();
}

void LtiPlant::reset() {
  x_.setZero();
  std::fill(history_.begin(), history_.end(), 0.0);
  head_ = 0;
  held_input_ = 0.0;
  k_ = 0;
  refresh_measurement_offset();
}

void LtiPlant::reset(const Eigen::Ref<const Eigen::VectorXd>& x0) {
  if (x0.size() != x_.size()) fail("reset: initial state has the wrong size");
  reset();
  x_ = x0;
}

void LtiPlant::seed_noise(std::uint64_t seed) {
  rng_.seed(seed);
  refresh_measurement_offset();
}

double LtiPlant::past_input(std::size_t samples_back) const {
  const std::size_t size = history_.size();
  return history_[(head_ + size - samples_back) % size];
}

void LtiPlant::step(double u) {
  history_[head_] = u;
  const auto d = static_cast<std::size_t>(delay_samples_);
  const double w = options_.input_disturbance.at(k_, time_s());
  const double u_late = past_input(d) + w;  // u_{k-d}: held over [t_k + τ, t_{k+1})
  x_next_.noalias() = ad_ * x_;
  x_next_ += u_late * bd_;
  if (fractional_delay_s_ != 0.0) x_next_ += (past_input(d + 1) + w) * bd_fraction_;  // u_{k-d-1}
  x_.swap(x_next_);
  held_input_ = u_late;
  head_ = (head_ + 1) % history_.size();
  ++k_;
  refresh_measurement_offset();
}

double LtiPlant::output_noise_free() const { return cd_.dot(x_) + dd_ * held_input_; }

void LtiPlant::refresh_measurement_offset() {
  double offset = options_.output_disturbance.at(k_, time_s());
  if (options_.measurement_noise_std > 0.0) offset += options_.measurement_noise_std * standard_gaussian();
  measurement_offset_ = offset;
}

double LtiPlant::standard_gaussian() {
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  constexpr double kScale = 1.0 / 18446744073709551616.0;  // 2^-64: u in (0, 1), never 0
  const double u1 = (static_cast<double>(rng_()) + 0.5) * kScale;
  const double u2 = (static_cast<double>(rng_()) + 0.5) * kScale;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

StateSpace LtiPlant::delay_free_realisation() const {
  const Eigen::Index n = ad_.rows(), d = delay_samples_;
  const Eigen::Index size = n + d + 1;  // x, then u_{k-1} .. u_{k-d-1}
  StateSpace z;
  z.A = Eigen::MatrixXd::Zero(size, size);
  z.B = Eigen::VectorXd::Zero(size);
  z.C = Eigen::RowVectorXd::Zero(size);
  z.D = 0.0;
  z.A.topLeftCorner(n, n) = ad_;
  if (d == 0) {
    z.B.head(n) = bd_;  // u_{k-d} = u_k
  } else {
    z.A.block(0, n + d - 1, n, 1) = bd_;  // u_{k-d} is slot d
  }
  z.A.block(0, n + d, n, 1) = bd_fraction_;  // u_{k-d-1} is slot d + 1
  z.B(n) = 1.0;                              // u_k becomes u_{(k+1)-1}
  for (Eigen::Index j = 1; j <= d; ++j) z.A(n + j, n + j - 1) = 1.0;  // shift register
  z.C.head(n) = cd_;
  z.C(n + d) = dd_;  // D u_{k-1-d}
  return z;
}

void LtiPlant::markov_parameters(Eigen::Ref<Eigen::VectorXd> g) const {
  g.setZero();
  const Eigen::Index first = static_cast<Eigen::Index>(delay_samples_) + 1;
  if (g.size() <= first) return;
  // u_k enters x_{k+d+1} through Bd and x_{k+d+2} through Bd_fraction; D reaches y_{k+d+1}.
  Eigen::VectorXd state = bd_;  // x_{k+d+1}
  g[first] = cd_.dot(state) + dd_;
  Eigen::VectorXd next = state;
  for (Eigen::Index j = first + 1; j < g.size(); ++j) {
    next.noalias() = ad_ * state;
    if (j == first + 1) next += bd_fraction_;
    state = next;
    g[j] = cd_.dot(state);
  }
}

}  // namespace iterum::plant
