#include "supervisor/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "supervisor/results.hpp"

namespace iterum::supervisor {

PidTuning tune_pid(const config::ExperimentConfig& cfg, const roles::TrialData& d) {
  PidTuning t;
  const auto& g = cfg.controller.gains;
  t.pid1 = g;
  const Eigen::Index n = d.samples();
  Eigen::VectorXd e_um(n), delta_u_V(n);
  learning::PidController pid1(g, cfg.sample_time_s);  // PID1 on the error to x_d alone
  for (Eigen::Index k = 0; k < n; ++k) {
    e_um[k] = (d.reference_m[k] - d.position_m[k]) * 1e6;
    delta_u_V[k] = d.control_V[k] - d.feedforward_V[k] - pid1.update(d.reference_m[k], d.position_m[k]).voltage_V;
  }
  learning::PidAutotunerConfig ac;
  ac.sample_time_s = cfg.sample_time_s;
  const learning::PidAutotuner tuner(ac);
  if (cfg.tuning.fit_from_s >= 0) {
    const auto first = static_cast<Eigen::Index>(std::lround(cfg.tuning.fit_from_s / cfg.sample_time_s));
    const auto last = static_cast<Eigen::Index>(std::lround(cfg.tuning.fit_to_s / cfg.sample_time_s));
    t.fit = tuner.fit(e_um, delta_u_V, first, std::min(last, n - 1) - first);
  } else {
    t.fit = tuner.fit(e_um, delta_u_V);  // (4.11) over the whole cycle, as the thesis does
  }
  if (t.fit.status == learning::PidFitStatus::kOk) t.final_pid = learning::combine_pid1_pid2(t.pid1, t.fit.pid2);
  return t;
}

Eigen::VectorXd step_sequence_m(const config::TuningConfig& t, double h, Eigen::Index n) {
  // Whole samples per set point, as step_metrics() cuts the trial: k h / hold in floating
  // point puts some boundaries a sample early (150 x 1e-3 / 0.05 = 2.9999999999999996).
  const auto hold = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::lround(t.step_hold_s / h)));
  Eigen::VectorXd r(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k / hold);
    r[k] = t.steps_m[std::min(i, t.steps_m.size() - 1)];
  }
  return r;
}

std::vector<learning::StepResponseMetrics> step_metrics(const config::TuningConfig& t, double h,
                                                        const roles::TrialData& d) {
  std::vector<learning::StepResponseMetrics> out;
  const auto hold = static_cast<Eigen::Index>(std::lround(t.step_hold_s / h));
  for (std::size_t i = 1; i < t.steps_m.size(); ++i) {
    const Eigen::Index from = static_cast<Eigen::Index>(i) * hold;
    if (from >= d.samples()) break;
    const Eigen::Index len = std::min(hold, d.samples() - from);
    out.push_back(learning::step_response_metrics(d.position_m.segment(from, len) * 1e6, t.steps_m[i - 1] * 1e6,
                                                  t.steps_m[i] * 1e6, h));
  }
  return out;
}

namespace {

using Steps = std::vector<learning::StepResponseMetrics>;

// Mean of one figure over the steps that reached it ("-" when none did).
template <class Figure>
std::string mean_of(const Steps& steps, Figure figure, const char* fmt) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& m : steps) {
    if (const auto v = figure(m)) sum += *v, ++n;
  }
  if (n == 0) return "-";
  char b[64];
  std::snprintf(b, sizeof b, fmt, sum / static_cast<double>(n));
  if (n < steps.size()) return std::string(b) + " (" + std::to_string(n) + " of " + std::to_string(steps.size()) + ")";
  return b;
}

std::string phase3_line(const PidTuning& t, const Phase3& p) {
  using M = learning::StepResponseMetrics;
  auto both = [&](const char* what, auto figure, const char* fmt) {
    return std::string(what) + " " + mean_of(p.pid1_steps, figure, fmt) + " -> " + mean_of(p.tuned_steps, figure, fmt);
  };
  const auto rise = [](const M& m) { return m.rose ? std::optional<double>(1e3 * m.rise_time_s) : std::nullopt; };
  const auto settling = [](const M& m) { return m.settled ? std::optional<double>(1e3 * m.settling_time_s) : std::nullopt; };
  const auto overshoot = [](const M& m) { return std::optional<double>(m.overshoot_percent); };
  char b[200];
  std::snprintf(b, sizeof b, "PID tuner, phase 3 (%s): alone on x_d e_rms %.3f -> %.3f um; on the steps (mean of %zu) ",
                t.usable() ? "PID1 -> the final PID" : "PID1 -> PID1 again, the fit is not usable", p.pid1_e_rms_um,
                p.tuned_e_rms_um, p.tuned_steps.size());
  return b + both("rise", rise, "%.3g ms") + ", " + both("settling", settling, "%.3g ms") + ", " +
         both("overshoot", overshoot, "%.3g %%");
}

}  // namespace

std::string write_tuning(const std::string& dir, const PidTuning& t, const Phase3* p3) {
  auto gains = [](const learning::PidTheta& p) {
    return nlohmann::ordered_json{{"kp_V_per_um", p.kp_V_per_um}, {"ki_V_per_um_s", p.ki_V_per_um_s},
                                  {"kd_V_s_per_um", p.kd_V_s_per_um}};
  };
  nlohmann::ordered_json j;
  const bool ok = t.fit.status == learning::PidFitStatus::kOk;
  j["pid1"] = gains(t.pid1);
  j["fit_ok"] = ok;
  char line[256];
  if (ok) {
    j["pid2"] = gains(t.fit.pid2);
    j["residual_rms_V"] = t.fit.residual_rms_V;
    j["filtered_delta_u_rms_V"] = t.fit.filtered_delta_u_rms_V;
    j["final"] = gains(t.final_pid.gains);
    const bool usable = t.final_pid.status == learning::FinalPidStatus::kOk;
    j["final_usable"] = usable;
    std::snprintf(line, sizeof line,
                  "PID tuner, phase 2: PID2 = (%.4f, %.4f, %.5f), final PID = (%.4f, %.4f, %.5f) (kp V/um, ki V/(um s), "
                  "kd V s/um): %s",
                  t.fit.pid2.kp_V_per_um, t.fit.pid2.ki_V_per_um_s, t.fit.pid2.kd_V_s_per_um,
                  t.final_pid.gains.kp_V_per_um, t.final_pid.gains.ki_V_per_um_s, t.final_pid.gains.kd_V_s_per_um,
                  usable ? "usable" : "not usable (a negative gain); phase 3 validates PID1 again");
  } else {
    std::snprintf(line, sizeof line, "PID tuner, phase 2: PID2 fit refused (ill-conditioned or bad record): not usable");
  }
  if (p3) {
    auto steps = [](const std::vector<learning::StepResponseMetrics>& v) {
      auto a = nlohmann::ordered_json::array();
      for (const auto& m : v) {
        // null, not a number, for a step that never rose or settled: no ratio or mean
        // of them can then pass for a figure.
        a.push_back({{"rise_time_s", m.rose ? nlohmann::ordered_json(m.rise_time_s) : nlohmann::ordered_json()},
                     {"settling_time_s", m.settled ? nlohmann::ordered_json(m.settling_time_s) : nlohmann::ordered_json()},
                     {"overshoot_percent", m.overshoot_percent},
                     {"e_max_um", m.e_max},
                     {"e_rms_um", m.e_rms}});
      }
      return a;
    };
    j["validated_gains"] = gains(t.validated());
    j["on_reference"] = {{"pid1_e_rms_um", p3->pid1_e_rms_um}, {"tuned_e_rms_um", p3->tuned_e_rms_um}};
    j["steps"] = {{"pid1", steps(p3->pid1_steps)}, {"tuned", steps(p3->tuned_steps)}};
    if (!dir.empty()) write_file_atomically(dir + "/pid_tuning.json", j.dump(2) + "\n");
    return phase3_line(t, *p3);
  }
  if (!dir.empty()) write_file_atomically(dir + "/pid_tuning.json", j.dump(2) + "\n");
  return line;
}

}  // namespace iterum::supervisor
