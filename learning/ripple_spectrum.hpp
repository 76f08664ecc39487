// Frequency analysis of thesis section 2.3: the force ripple is periodic in position,
// so the control signal recorded at constant low velocity is put on a uniform position
// grid and its spectrum (FFTW) gives the ripple's spatial frequencies (2.12)-(2.13).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace iterum::learning {

struct SpectralPeak {
  double frequency_per_m = 0.0;  // spatial frequency (1/m; the thesis quotes 1/mm)
  double amplitude = 0.0;        // of the sinusoid, in the signal's unit
};

struct Spectrum {
  std::vector<double> frequency_per_m;
  std::vector<double> amplitude;
  std::vector<SpectralPeak> peaks;  // strongest first
};

// Linear interpolation of (position, value) samples onto a uniform grid of `spacing_m`
// from the first to the last position. Positions must increase strictly (constant
// velocity motion); throws std::invalid_argument otherwise.
Eigen::VectorXd resample_on_position(const Eigen::Ref<const Eigen::VectorXd>& position_m,
                                     const Eigen::Ref<const Eigen::VectorXd>& value, double spacing_m);

class RippleSpectrumAnalyzer {
 public:
  // samples: length of the uniformly spaced signal; the FFT is zero-padded to
  // zero_pad_factor times that (finer frequency grid for the peak search).
  RippleSpectrumAnalyzer(std::size_t samples, double spacing_m, int zero_pad_factor = 8);

  // Mean removed (the DC of (2.13) is ignored, as in Figure 2.5), Hann window; peaks are
  // local maxima at least min_relative of the strongest, refined by a parabola through
  // the log magnitudes of the three bins around each. Throws on a length mismatch.
  Spectrum analyze(const Eigen::Ref<const Eigen::VectorXd>& signal, std::size_t max_peaks,
                   double min_relative = 0.02) const;

 private:
  std::size_t n_, padded_;
  double spacing_m_;
  Eigen::VectorXd window_;
};

}  // namespace iterum::learning
