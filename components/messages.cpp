#include "components/messages.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace iterum::nodes {
namespace {
Eigen::VectorXd vector_of(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}
void assign(std::vector<double>& v, const Eigen::VectorXd& x) { v.assign(x.data(), x.data() + x.size()); }
}  // namespace

roles::LearningUpdate to_update(const msg::LearningUpdate& m) {
  roles::LearningUpdate u;
  u.apply_to_trial = static_cast<int>(m.apply_to_trial());
  u.based_on_trial = static_cast<int>(m.based_on_trial());
  u.reference_offset_m = vector_of(m.reference_offset_m());
  u.feedforward_V = vector_of(m.feedforward_V());
  u.pid_gains = vector_of(m.pid_gains());
  u.reference_m = vector_of(m.reference_m());
  return u;
}

void to_message(const roles::LearningUpdate& u, std::uint64_t run, msg::LearningUpdate& m) {
  m.run_id(run);
  m.apply_to_trial(static_cast<uint32_t>(u.apply_to_trial));
  m.based_on_trial(static_cast<uint32_t>(u.based_on_trial));
  assign(m.reference_offset_m(), u.reference_offset_m);
  assign(m.feedforward_V(), u.feedforward_V);
  assign(m.pid_gains(), u.pid_gains);
  assign(m.reference_m(), u.reference_m);
}

void to_message(const roles::TrialData& d, std::uint64_t run, msg::TrialRecord& m) {
  m.run_id(run);
  m.trial(static_cast<uint32_t>(d.trial));
  m.axes(static_cast<uint32_t>(d.axes));
  m.applied_update_trial(static_cast<uint32_t>(d.applied_update_trial));
  m.held_actuations(static_cast<uint32_t>(d.held_actuations));
  m.saturated_samples(static_cast<uint32_t>(d.limits.saturated));
  m.end_stop_samples(static_cast<uint32_t>(d.limits.end_stop));
  m.wall_time_s(d.wall_time_s);
  assign(m.reference_m(), d.reference_m);
  assign(m.reference_offset_m(), d.reference_offset_m);
  assign(m.rbf_offset_m(), d.rbf_offset_m);
  assign(m.position_m(), d.position_m);
  assign(m.feedback_V(), d.feedback_V);
  assign(m.feedforward_V(), d.feedforward_V);
  assign(m.control_V(), d.control_V);
  assign(m.applied_input(), d.applied_V);
  m.parameter_count(static_cast<uint32_t>(d.estimates.cols()));
  // Row by row (sample by sample), independent of Eigen's storage order.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = d.estimates;
  m.parameter_estimates().assign(rows.data(), rows.data() + rows.size());
}

bool is_running(const msg::NodeStatus& s, const char* role, std::uint64_t run) {
  return s.role() == role && s.run_id() == run && s.state() == msg::NODE_RUNNING;
}

std::string identity(const msg::NodeStatus& s) { return s.host() + ":" + std::to_string(s.pid()); }

msg::RunEvent run_event(std::uint64_t run, const std::string& role, int trial, msg::RunEventKind kind,
                        const std::string& text) {
  msg::RunEvent e;
  e.run_id(run);
  e.role(role);
  e.trial(static_cast<uint32_t>(trial));
  e.kind(kind);
  e.text(text);
  return e;
}

std::string loop_summary_text(const components::LatencySummary& l) {
  char line[200];
  std::snprintf(line, sizeof line,
                "loop (measurement -> actuation): p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.1f ms over %llu steps",
                l.p50_us, l.p99_us, l.p999_us, l.max_us / 1e3, static_cast<unsigned long long>(l.count));
  return line;
}

std::string axis_skew_text(const components::LatencySummary& l, std::size_t plant_nodes) {
  char line[240];
  std::snprintf(line, sizeof line,
                "axis skew (one step's measurements from %zu plant nodes, last received minus first): p50 %.0f us, "
                "p99 %.0f us, max %.1f ms over %llu steps",
                plant_nodes, l.p50_us, l.p99_us, l.max_us / 1e3, static_cast<unsigned long long>(l.count));
  return line;
}

std::string held_summary_text(long held, long steps, long held_after_late_start, double worst_wake_late_s) {
  char line[240];
  std::snprintf(line, sizeof line,
                "%ld held actuations of %ld steps (%ld of them in steps this thread began more than half a period "
                "late), worst wake-up %.3f ms late",
                held, steps, held_after_late_start, worst_wake_late_s * 1e3);
  return line;
}

namespace {
// A figure as the trial line ("%9.4f") shows it, so the progress line prints what it did
// when it read that line.
double as_printed(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4f", x);
  return std::strtod(b, nullptr);
}
}  // namespace

std::optional<TrialFigures> finished_trial(const msg::NodeStatus& s, std::uint64_t run, int shown) {
  if (s.role() != "supervisor" || s.run_id() != run) return std::nullopt;
  if (s.state() != msg::NODE_RUNNING && s.state() != msg::NODE_DONE) return std::nullopt;
  // A supervisor that (re)started has no figures yet: NaN.
  if (static_cast<int>(s.trial()) <= shown || !std::isfinite(s.e_max()) || !std::isfinite(s.e_rms())) return std::nullopt;
  return TrialFigures{static_cast<int>(s.trial()), as_printed(s.e_max()), as_printed(s.e_rms()),
                      s.unit() == "1" ? "" : s.unit(), static_cast<long long>(s.held_actuations())};
}

std::vector<double> trial_error(const msg::TrialRecord& m) {
  const auto& r = m.reference_m();
  const auto& x = m.position_m();
  if (r.size() != x.size()) return {};
  std::vector<double> e(r.size());
  for (std::size_t k = 0; k < e.size(); ++k) e[k] = r[k] - x[k];
  return e;
}

std::string presumed_dead_text(const std::string& role, double silent_s, unsigned trial, unsigned step) {
  char b[200];
  std::snprintf(b, sizeof b, "the %s has sent no status for %.1f s (last seen in trial %u, step %u): presumed dead",
                role.c_str(), silent_s, trial, step);
  return b;
}

}  // namespace iterum::nodes
