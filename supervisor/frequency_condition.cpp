#include "supervisor/frequency_condition.hpp"

#include <algorithm>
#include <cmath>

#include "learning/zero_phase_filter.hpp"

namespace iterum::supervisor {
namespace {
constexpr double kPi = 3.14159265358979323846;

// g where the stable response has died out (the symbol's sum stops there).
Eigen::Index significant_length(const Eigen::VectorXd& g) {
  const double peak = g.size() ? g.cwiseAbs().maxCoeff() : 0.0;
  Eigen::Index len = g.size();
  while (len > 1 && std::abs(g[len - 1]) <= 1e-9 * peak) --len;
  return len;
}

std::complex<double> symbol(const Eigen::VectorXd& g, Eigen::Index len, double h, double w) {
  // Horner in z^-1: sum_j g[j] z^-j.
  const std::complex<double> z1 = std::polar(1.0, -w * h);
  std::complex<double> s = 0.0;
  for (Eigen::Index j = len; j-- > 0;) s = s * z1 + g[j];
  return s;
}
// One frequency of the condition: the curve, its sup and where, the band above 1.
void add_point(FrequencyCondition& c, double w, double f, double unfiltered) {
  c.curve.push_back({w, f, unfiltered});
  if (f > c.sup) {
    c.sup = f;
    c.sup_w_rad_s = w;
  }
  c.unfiltered_sup = std::max(c.unfiltered_sup, unfiltered);
  if (f > 1.0) {
    if (c.band_low_rad_s == 0.0) c.band_low_rad_s = w;
    c.band_high_rad_s = w;
  }
}
}  // namespace

std::complex<double> impulse_response_symbol(const Eigen::VectorXd& g, double h, double w) {
  return symbol(g, significant_length(g), h, w);
}

FrequencyCondition frequency_condition(const Eigen::VectorXd& g, double h, const Response& l, const Gain& q,
                                       int points) {
  FrequencyCondition c;
  const Eigen::Index len = significant_length(g);
  c.curve.reserve(static_cast<std::size_t>(points));
  for (int i = 1; i <= points; ++i) {
    const double w = kPi / h * i / points;
    const double unfiltered = std::abs(1.0 - l(w) * symbol(g, len, h, w));
    add_point(c, w, (q ? q(w) : 1.0) * unfiltered, unfiltered);
  }
  return c;
}

FrequencyCondition mimo_frequency_condition(const ImpulseMatrix& g, double h, const MatrixSymbol& q,
                                            const MatrixSymbol& k, const MatrixSymbol& l, int points) {
  FrequencyCondition c;
  Eigen::Index len[2][2];
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) len[i][j] = significant_length(g.g[i][j]);
  }
  auto sigma_max = [](const Eigen::Matrix2cd& m) { return Eigen::JacobiSVD<Eigen::Matrix2cd>(m).singularValues()[0]; };
  c.curve.reserve(static_cast<std::size_t>(points));
  for (int p = 1; p <= points; ++p) {
    const double w = kPi / h * p / points;
    Eigen::Matrix2cd G;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) G(i, j) = symbol(g.g[i][j], len[i][j], h, w);
    }
    const double f = sigma_max(q(w) - k(w) * G);
    add_point(c, w, f, sigma_max(Eigen::Matrix2cd::Identity() - l(w) * G));
  }
  return c;
}

double largest_monotonic_gain(const Eigen::VectorXd& g, double h, int lead, int points) {
  // |1 - K phi| < 1  <=>  0 < K < 2 Re(phi) / |phi|^2, for every w where phi != 0.
  const Eigen::Index len = significant_length(g);
  double k = INFINITY;
  double peak = 0.0;
  std::vector<std::complex<double>> phi;
  for (int i = 1; i <= points; ++i) {
    const double w = kPi / h * i / points;
    phi.push_back(std::polar(1.0, w * h * lead) * symbol(g, len, h, w));
    peak = std::max(peak, std::abs(phi.back()));
  }
  for (const auto& p : phi) {
    if (std::abs(p) <= 1e-9 * peak) continue;  // no response there: any K leaves it alone
    if (p.real() <= 0.0) return 0.0;
    k = std::min(k, 2.0 * p.real() / std::norm(p));
  }
  return std::isfinite(k) ? k : 0.0;
}

double largest_monotonic_q_cutoff_hz(const Eigen::VectorXd& g, double h, const Response& l, int order) {
  const double nyquist = 0.5 / h;
  // The factor grows with the cutoff; bisect on a log scale between 1e-4 and 0.999 Nyquist.
  auto sup_with = [&](double fc) {
    const learning::ZeroPhaseLowPass q(order, fc, h);
    return frequency_condition(g, h, l, [&](double w) { return q.zero_phase_gain(w); }, 512).sup;
  };
  double lo = 1e-4 * nyquist, hi = 0.999 * nyquist;
  if (sup_with(lo) >= 1.0) return 0.0;
  if (sup_with(hi) < 1.0) return hi;
  for (int i = 0; i < 40; ++i) {
    const double mid = std::sqrt(lo * hi);
    (sup_with(mid) < 1.0 ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace iterum::supervisor
