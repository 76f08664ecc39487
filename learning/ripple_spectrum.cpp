#include "learning/ripple_spectrum.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <stdexcept>

namespace iterum::learning {

Eigen::VectorXd resample_on_position(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
                                     double spacing_m) {
  if (x.size() != v.size() || x.size() < 2) throw std::invalid_argument("resample_on_position: need matching samples");
  if (!(spacing_m > 0)) throw std::invalid_argument("resample_on_position: spacing must be positive");
  for (Eigen::Index i = 1; i < x.size(); ++i) {
    if (!(x[i] > x[i - 1])) throw std::invalid_argument("resample_on_position: positions must increase strictly");
  }
  const auto n = static_cast<Eigen::Index>(std::floor((x[x.size() - 1] - x[0]) / spacing_m)) + 1;
  Eigen::VectorXd out(n);
  Eigen::Index j = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double p = x[0] + static_cast<double>(i) * spacing_m;
    while (j + 2 < x.size() && x[j + 1] < p) ++j;
    const double w = (p - x[j]) / (x[j + 1] - x[j]);
    out[i] = (1 - w) * v[j] + w * v[j + 1];
  }
  return out;
}

RippleSpectrumAnalyzer::RippleSpectrumAnalyzer(std::size_t samples, double spacing_m, int zero_pad_factor)
    : n_(samples), padded_(samples * static_cast<std::size_t>(zero_pad_factor)), spacing_m_(spacing_m) {
  if (samples < 16) throw std::invalid_argument("RippleSpectrumAnalyzer: need at least 16 samples");
  if (!(spacing_m > 0)) throw std::invalid_argument("RippleSpectrumAnalyzer: spacing must be positive");
  if (zero_pad_factor < 1) throw std::invalid_argument("RippleSpectrumAnalyzer: zero-pad factor must be >= 1");
  window_.resize(static_cast<Eigen::Index>(n_));
  const double pi = 3.14159265358979323846;
  for (std::size_t i = 0; i < n_; ++i) {
    window_[static_cast<Eigen::Index>(i)] = 0.5 - 0.5 * std::cos(2 * pi * static_cast<double>(i) / static_cast<double>(n_ - 1));
  }
}

Spectrum RippleSpectrumAnalyzer::analyze(const Eigen::Ref<const Eigen::VectorXd>& signal, std::size_t max_peaks,
                                         double min_relative) const {
  if (static_cast<std::size_t>(signal.size()) != n_) throw std::invalid_argument("RippleSpectrumAnalyzer: wrong length");
  // FFTW with FFTW_ESTIMATE: no timing-dependent planning, so results are reproducible.
  auto in_deleter = [](double* p) { fftw_free(p); };
  auto out_deleter = [](fftw_complex* p) { fftw_free(p); };
  std::unique_ptr<double, decltype(in_deleter)> in(fftw_alloc_real(padded_), in_deleter);
  const std::size_t bins = padded_ / 2 + 1;
  std::unique_ptr<fftw_complex, decltype(out_deleter)> out(fftw_alloc_complex(bins), out_deleter);
  fftw_plan plan = fftw_plan_dft_r2c_1d(static_cast<int>(padded_), in.get(), out.get(), FFTW_ESTIMATE);
  const double mean = signal.mean();
  for (std::size_t i = 0; i < padded_; ++i) {
    in.get()[i] = i < n_ ? (signal[static_cast<Eigen::Index>(i)] - mean) * window_[static_cast<Eigen::Index>(i)] : 0.0;
  }
  fftw_execute(plan);
  fftw_destroy_plan(plan);

  Spectrum s;
  s.frequency_per_m.resize(bins);
  s.amplitude.resize(bins);
  const double gain = 2.0 / window_.sum();  // sinusoid amplitude from a Hann-windowed bin
  for (std::size_t k = 0; k < bins; ++k) {
    s.frequency_per_m[k] = static_cast<double>(k) / (static_cast<double>(padded_) * spacing_m_);
    s.amplitude[k] = gain * std::hypot(out.get()[k][0], out.get()[k][1]);
  }
  s.amplitude[0] = 0.0;
  double strongest = 0.0;
  for (double a : s.amplitude) strongest = std::max(strongest, a);
  for (std::size_t k = 1; k + 1 < bins; ++k) {
    const double a = s.amplitude[k];
    if (a < s.amplitude[k - 1] || a < s.amplitude[k + 1] || a < min_relative * strongest || a <= 0) continue;
    // Parabola through the log magnitudes: exact for a Gaussian-like main lobe.
    const double l = std::log(std::max(s.amplitude[k - 1], 1e-300)), c = std::log(a),
                 r = std::log(std::max(s.amplitude[k + 1], 1e-300));
    const double den = l - 2 * c + r;
    const double delta = den < 0 ? 0.5 * (l - r) / den : 0.0;
    const double df = 1.0 / (static_cast<double>(padded_) * spacing_m_);
    s.peaks.push_back({s.frequency_per_m[k] + delta * df, std::exp(c - 0.25 * (l - r) * delta)});
  }
  std::sort(s.peaks.begin(), s.peaks.end(), [](const SpectralPeak& a, const SpectralPeak& b) { return a.amplitude > b.amplitude; });
  if (s.peaks.size() > max_peaks) s.peaks.resize(max_peaks);
  return s;
}

}  // namespace iterum::learning
