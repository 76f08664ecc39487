// Per-trial tracking figures used throughout the thesis.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace iterum::learning {

struct TrackingMetrics {
  double e_max = 0.0;  // max |e|, same unit as the input
  double e_rms = 0.0;  // sqrt(mean(e^2))
};

inline TrackingMetrics tracking_metrics(const Eigen::Ref<const Eigen::VectorXd>& error) {
  if (error.size() == 0) return {};
  return {error.cwiseAbs().maxCoeff(), std::sqrt(error.squaredNorm() / static_cast<double>(error.size()))};
}

}  // namespace iterum::learning
