#include "components/sample_checks.hpp"

#include <algorithm>
#include <cmath>

namespace iterum::checks {

bool all_finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

bool to_trial(const msg::TrialRecord& m, std::size_t n_per_axis, int axes, roles::TrialData& d) {
  if (m.axes() != static_cast<std::uint32_t>(axes)) return false;
  const std::size_t n = n_per_axis * static_cast<std::size_t>(axes);
  for (const auto* ch : {&m.reference_m(), &m.reference_offset_m(), &m.rbf_offset_m(), &m.position_m(),
                         &m.feedback_V(), &m.feedforward_V(), &m.control_V(), &m.applied_input()}) {
    if (ch->size() != n || !all_finite(*ch)) return false;
  }
  if (m.parameter_estimates().size() != n * m.parameter_count() || !all_finite(m.parameter_estimates())) return false;
  auto map = [](const std::vector<double>& v) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  };
  d.trial = static_cast<int>(m.trial());
  d.axes = axes;
  d.applied_update_trial = static_cast<int>(m.applied_update_trial());
  d.held_actuations = static_cast<int>(m.held_actuations());
  d.limits = {static_cast<int>(m.saturated_samples()), static_cast<int>(m.end_stop_samples())};
  d.wall_time_s = m.wall_time_s();
  d.reference_m = map(m.reference_m());
  d.reference_offset_m = map(m.reference_offset_m());
  d.rbf_offset_m = map(m.rbf_offset_m());
  d.position_m = map(m.position_m());
  d.feedback_V = map(m.feedback_V());
  d.feedforward_V = map(m.feedforward_V());
  d.control_V = map(m.control_V());
  d.applied_V = map(m.applied_input());
  d.estimates = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      m.parameter_estimates().data(), static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(m.parameter_count()));
  return true;
}

bool valid_update(const msg::LearningUpdate& s, std::uint64_t run, std::uint32_t min_trial, std::size_t n_per_axis,
                  int axes) {
  const std::size_t n = n_per_axis * static_cast<std::size_t>(axes);
  const auto len_ok = [&](std::size_t len) { return len == 0 || len == n; };
  return s.run_id() == run && s.apply_to_trial() >= min_trial && len_ok(s.reference_offset_m().size()) &&
         len_ok(s.feedforward_V().size()) && len_ok(s.reference_m().size()) &&
         (s.pid_gains().empty() || s.pid_gains().size() == 3 * static_cast<std::size_t>(axes)) &&
         std::all_of(s.pid_gains().begin(), s.pid_gains().end(), [](double g) { return g >= 0.0; }) &&
         all_finite(s.reference_offset_m()) && all_finite(s.feedforward_V()) && all_finite(s.reference_m()) &&
         all_finite(s.pid_gains());
}

}  // namespace iterum::checks
