// Set-point step figures for the non-repetitive comparison of thesis section 4.3
// (Figures 4.10-4.11: "shorter rise time and settling time"). The thesis names the
// figures but defines none of them; the textbook definitions used here:
//   rise time      10 % -> 90 % of the step, first crossings, linearly interpolated
//   settling time  from the step until the response last enters the ±band (2 % of the
//                  step) around the target for good, linearly interpolated
//   overshoot      largest excursion beyond the target in the step's direction, % of |step|
//   e_max, e_rms   of target - response over the segment (index 0 is the step instant, so
//                  for a causal loop e_max is |step| itself)
// Pure function of the samples; same unit in as out (µm in -> µm out).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace iterum::learning {

enum class StepMetricsStatus { kOk, kEmpty, kZeroStep, kNonFinite, kBadSettings };

struct StepResponseMetrics {
  StepMetricsStatus status = StepMetricsStatus::kEmpty;
  bool rose = false;     // reached the high rise level within the segment
  bool settled = false;  // inside the band at the end of the segment
  double rise_time_s = std::numeric_limits<double>::quiet_NaN();
  double settling_time_s = std::numeric_limits<double>::quiet_NaN();
  double overshoot_percent = 0.0;
  double e_max = 0.0;
  double e_rms = 0.0;
};

// response[k] is the output k samples after the set point stepped from initial_value
// to final_value (response[0]: the sample at which the new set point first applies).
inline StepResponseMetrics step_response_metrics(const Eigen::Ref<const Eigen::VectorXd>& response,
                                                 double initial_value, double final_value, double sample_time_s,
                                                 double settling_band_fraction = 0.02,
                                                 double rise_low_fraction = 0.1,
                                                 double rise_high_fraction = 0.9) {
  StepResponseMetrics m;
  const Eigen::Index n = response.size();
  if (n == 0) return m;
  if (!std::isfinite(initial_value) || !std::isfinite(final_value) || !response.allFinite()) {
    m.status = StepMetricsStatus::kNonFinite;
    return m;
  }
  if (!(sample_time_s > 0.0) || !(settling_band_fraction > 0.0) || !(rise_low_fraction >= 0.0) ||
      !(rise_high_fraction > rise_low_fraction) || !(rise_high_fraction <= 1.0)) {
    m.status = StepMetricsStatus::kBadSettings;
    return m;
  }
  const double step = final_value - initial_value;
  if (step == 0.0) {
    m.status = StepMetricsStatus::kZeroStep;
    return m;
  }
  m.status = StepMetricsStatus::kOk;
  const double h = sample_time_s;
  // Progress along the step: 0 at initial_value, 1 at final_value, whatever the sign.
  auto progress = [&](Eigen::Index k) { return (response[k] - initial_value) / step; };
  // Time at which progress crosses `level` between samples k-1 and k (k >= 1).
  auto crossing = [&](Eigen::Index k, double level) {
    const double p0 = progress(k - 1), p1 = progress(k);
    const double frac = p1 != p0 ? (level - p0) / (p1 - p0) : 1.0;
    return (static_cast<double>(k - 1) + frac) * h;
  };

  double t_low = std::numeric_limits<double>::quiet_NaN();
  double max_progress = -std::numeric_limits<double>::infinity();
  double sum_sq = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double p = progress(k);
    if (std::isnan(t_low) && p >= rise_low_fraction) t_low = k == 0 ? 0.0 : crossing(k, rise_low_fraction);
    if (!m.rose && p >= rise_high_fraction) {
      m.rose = true;
      m.rise_time_s = (k == 0 ? 0.0 : crossing(k, rise_high_fraction)) - t_low;
    }
    if (p > max_progress) max_progress = p;
    const double e = final_value - response[k];
    sum_sq += e * e;
    if (std::abs(e) > m.e_max) m.e_max = std::abs(e);
  }
  m.e_rms = std::sqrt(sum_sq / static_cast<double>(n));
  m.overshoot_percent = max_progress > 1.0 ? 100.0 * (max_progress - 1.0) : 0.0;

  // Settling: walk back from the end to the last sample outside the band.
  auto inside = [&](Eigen::Index k) { return std::abs(progress(k) - 1.0) <= settling_band_fraction; };
  m.settled = inside(n - 1);
  if (m.settled) {
    Eigen::Index k = n - 1;
    while (k > 0 && inside(k - 1)) --k;
    if (k == 0) {
      m.settling_time_s = 0.0;
    } else {
      // progress(k-1) is outside, progress(k) inside: interpolate the band edge it crossed.
      const double edge = progress(k - 1) > 1.0 ? 1.0 + settling_band_fraction : 1.0 - settling_band_fraction;
      m.settling_time_s = crossing(k, edge);
    }
  }
  return m;
}

}  // namespace iterum::learning
