#include "learning/zero_phase_filter.hpp"

#include <cmath>
#include <stdexcept>

namespace iterum::learning {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

ZeroPhaseLowPass::ZeroPhaseLowPass(int order, double cutoff_hz, double sample_time_s)
    : order_(order), cutoff_hz_(cutoff_hz), h_(sample_time_s) {
  if (order < 1 || order > 8) throw std::invalid_argument("ZeroPhaseLowPass: order must be 1..8");
  if (!(sample_time_s > 0.0) || !std::isfinite(sample_time_s)) {
    throw std::invalid_argument("ZeroPhaseLowPass: sample time must be > 0");
  }
  if (!(cutoff_hz > 0.0) || !(cutoff_hz < 0.5 / sample_time_s)) {
    throw std::invalid_argument("ZeroPhaseLowPass: cutoff must be in (0, Nyquist)");
  }
  // Pre-warped analogue cutoff; the bilinear map s = (2/h)(z-1)/(z+1) puts it at cutoff_hz.
  const double k = std::tan(kPi * cutoff_hz * sample_time_s);  // = Omega_c h / 2
  auto digital_pole = [&](std::complex<double> s_normalised) {  // s / Omega_c of the prototype
    const std::complex<double> s = s_normalised * k;
    return (1.0 + s) / (1.0 - s);
  };
  // Prototype poles exp(j pi (2m + n - 1) / (2n)), m = 1..n: conjugate pairs, and -1 for odd n.
  for (int m = 1; m <= order / 2; ++m) {
    const double angle = kPi * (2.0 * m + order - 1.0) / (2.0 * order);
    const std::complex<double> z = digital_pole(std::polar(1.0, angle));
    SecondOrderSection s;
    s.a1 = -2.0 * z.real();
    s.a2 = std::norm(z);
    const double g = (1.0 + s.a1 + s.a2) / 4.0;  // zeros at z = -1 (twice), unit DC gain
    s.b0 = g;
    s.b1 = 2.0 * g;
    s.b2 = g;
    sections_.push_back(s);
  }
  if (order % 2 == 1) {
    const double p = digital_pole(-1.0).real();
    SecondOrderSection s;
    s.a1 = -p;
    const double g = (1.0 - p) / 2.0;  // zero at z = -1
    s.b0 = g;
    s.b1 = g;
    sections_.push_back(s);
  }
  pad_ = 3 * (2 * static_cast<int>(sections_.size()) + 1);
}

std::complex<double> ZeroPhaseLowPass::response(double w) const {
  const std::complex<double> z1 = std::polar(1.0, -w * h_);  // z^-1
  std::complex<double> h = 1.0;
  for (const auto& s : sections_) h *= (s.b0 + z1 * (s.b1 + z1 * s.b2)) / (1.0 + z1 * (s.a1 + z1 * s.a2));
  return h;
}

// Direct form II transposed, each section started at its steady state for the first
// input sample (unit DC gain: s2 = (b2 - a2) x0, s1 = (1 - b0) x0).
void ZeroPhaseLowPass::pass(Eigen::Index n) {
  for (const auto& s : sections_) {
    const double x0 = work_[0];
    double s1 = (1.0 - s.b0) * x0, s2 = (s.b2 - s.a2) * x0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double x = work_[i];
      const double y = s.b0 * x + s1;
      s1 = s.b1 * x - s.a1 * y + s2;
      s2 = s.b2 * x - s.a2 * y;
      work_[i] = y;
    }
  }
}

void ZeroPhaseLowPass::apply(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y) {
  const Eigen::Index n = x.size();
  if (y.size() != n) throw std::invalid_argument("ZeroPhaseLowPass::apply: output of another length");
  if (n == 0) return;
  const Eigen::Index pad = std::min<Eigen::Index>(pad_, n - 1);
  const Eigen::Index total = n + 2 * pad;
  if (work_.size() < total) work_.resize(total);
  // Odd extension: x(-i) = 2 x(0) - x(i), x(n-1+i) = 2 x(n-1) - x(n-1-i).
  for (Eigen::Index i = 0; i < pad; ++i) {
    work_[pad - 1 - i] = 2.0 * x[0] - x[i + 1];
    work_[pad + n + i] = 2.0 * x[n - 1] - x[n - 2 - i];
  }
  work_.segment(pad, n) = x;
  pass(total);
  work_.head(total).reverseInPlace();
  pass(total);
  work_.head(total).reverseInPlace();
  y = work_.segment(pad, n);
}

}  // namespace iterum::learning
