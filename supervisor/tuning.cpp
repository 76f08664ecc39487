#include "supervisor/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "supervisor/results.hpp"

namespace iterum::supervisor {

namespace {

// x_d and v_d of the configured trajectory, per sample (the nonlinear terms' arguments).
void desired_position_velocity(const config::ExperimentConfig& cfg, Eigen::VectorXd& x_d_m, Eigen::VectorXd& v_d_m_s) {
  const auto xd = roles::desired_trajectory(cfg);
  x_d_m.resize(static_cast<Eigen::Index>(xd.size()));
  v_d_m_s.resize(x_d_m.size());
  for (std::size_t k = 0; k < xd.size(); ++k) {
    x_d_m[static_cast<Eigen::Index>(k)] = xd[k].position_m;
    v_d_m_s[static_cast<Eigen::Index>(k)] = xd[k].velocity_m_s;
  }
}

}  // namespace

int compensated_delay_samples(const config::ExperimentConfig& cfg) {
  if (cfg.learning.law != config::LearningLaw::kRepetitiveControl || cfg.learning.rc.usual) return 0;
  return static_cast<int>(std::lround(cfg.learning.rc.assumed_delay_s / cfg.sample_time_s));
}

PidTuning tune_pid(const config::ExperimentConfig& cfg, const roles::TrialData& d,
                   const Eigen::VectorXd& learned_feedforward_V) {
  PidTuning t;
  const auto& g = cfg.controller.gains;
  t.pid1 = g;
  const Eigen::Index n = d.samples();
  if (learned_feedforward_V.size() != n) throw std::invalid_argument("tune_pid: the learned feedforward has the wrong length");
  Eigen::VectorXd e_um(n), delta_u_V(n);
  learning::PidController pid1(g, cfg.sample_time_s);  // PID1 on the error to x_d alone
  for (Eigen::Index k = 0; k < n; ++k) {
    e_um[k] = (d.reference_m[k] - d.position_m[k]) * 1e6;
    const double fixed_feedforward_V = d.feedforward_V[k] - learned_feedforward_V[k];
    delta_u_V[k] = d.control_V[k] - fixed_feedforward_V - pid1.update(d.reference_m[k], d.position_m[k]).voltage_V;
  }
  learning::PidAutotunerConfig ac;
  ac.sample_time_s = cfg.sample_time_s;
  const learning::PidAutotuner tuner(ac);
  Eigen::Index first = 0, count = n;
  if (cfg.tuning.fit_from_s >= 0) {
    first = static_cast<Eigen::Index>(std::lround(cfg.tuning.fit_from_s / cfg.sample_time_s));
    const auto last = static_cast<Eigen::Index>(std::lround(cfg.tuning.fit_to_s / cfg.sample_time_s));
    count = std::min(last, n - 1) - first;
    t.fit = tuner.fit(e_um, delta_u_V, first, count);
  } else {
    t.fit = tuner.fit(e_um, delta_u_V);  // (4.11) over the whole cycle, as the thesis does
  }
  if (t.fit.status == learning::PidFitStatus::kOk) t.final_pid = learning::combine_pid1_pid2(t.pid1, t.fit.pid2);
  if (cfg.tuning.nonlinear_equivalent) {
    NonlinearTuning nl;
    nl.terms.ripple_harmonics = cfg.tuning.ripple_harmonics;
    nl.terms.ripple_period_m = cfg.tuning.ripple_period_m;
    Eigen::VectorXd x_d_m, v_d_m_s;
    desired_position_velocity(cfg, x_d_m, v_d_m_s);
    nl.fit = learning::fit_nonlinear_equivalent(tuner, nl.terms, e_um, delta_u_V, x_d_m, v_d_m_s, first, count);
    if (nl.fit.status == learning::PidFitStatus::kOk) nl.final_pid = learning::combine_pid1_pid2(t.pid1, nl.fit.pid2);
    t.nonlinear = nl;
  }
  if (const int delay = compensated_delay_samples(cfg); delay > 0 && n > 1) {
    // The RC's cycle: samples 0..T-1, sample T (= n - 1) opens the next period.
    const Eigen::Index period = n - 1;
    Eigen::VectorXd e_ahead_um(n);
    for (Eigen::Index k = 0; k < n; ++k) e_ahead_um[k] = e_um[(k + delay) % period];
    t.delay_samples = delay;
    t.delay_compensated_fit = tuner.fit(e_ahead_um, delta_u_V, first, count);
  }
  return t;
}

Eigen::VectorXd nonlinear_feedforward_V(const config::ExperimentConfig& cfg, const NonlinearTuning& t) {
  Eigen::VectorXd x_d_m, v_d_m_s;
  desired_position_velocity(cfg, x_d_m, v_d_m_s);
  return learning::equivalent_feedforward_V(t.terms, t.fit.coefficients_V, x_d_m, v_d_m_s);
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

nlohmann::ordered_json gains_json(const learning::PidTheta& p) {
  return nlohmann::ordered_json{{"kp_V_per_um", p.kp_V_per_um}, {"ki_V_per_um_s", p.ki_V_per_um_s},
                                {"kd_V_s_per_um", p.kd_V_s_per_um}};
}

nlohmann::ordered_json fit_json(const learning::PidFitResult& f) {
  nlohmann::ordered_json j{{"fit_ok", f.status == learning::PidFitStatus::kOk}};
  if (f.status != learning::PidFitStatus::kOk) return j;
  j["pid2"] = gains_json(f.pid2);
  j["residual_rms_V"] = f.residual_rms_V;
  j["filtered_delta_u_rms_V"] = f.filtered_delta_u_rms_V;
  return j;
}

// The nonlinear equivalent's fit and the delay-compensated fit, when the run has them (the
// linear PID's keys above are chapter 4's and stay as they were).
void add_equivalents(nlohmann::ordered_json& j, const PidTuning& t, const Phase3* p3) {
  if (t.nonlinear) {
    const auto& nl = *t.nonlinear;
    nlohmann::ordered_json n{{"fit_ok", nl.fit.status == learning::PidFitStatus::kOk},
                             {"ripple_harmonics", nl.terms.ripple_harmonics},
                             {"ripple_period_m", nl.terms.ripple_period_m}};
    if (nl.fit.status == learning::PidFitStatus::kOk) {
      n["pid2"] = gains_json(nl.fit.pid2);
      n["coulomb_V"] = nl.fit.coefficients_V[0];
      auto sines = nlohmann::ordered_json::array(), cosines = nlohmann::ordered_json::array();
      for (int h = 1; h <= nl.terms.ripple_harmonics; ++h) {
        sines.push_back(nl.fit.coefficients_V[2 * h - 1]);
        cosines.push_back(nl.fit.coefficients_V[2 * h]);
      }
      n["ripple_sin_V"] = sines;
      n["ripple_cos_V"] = cosines;
      n["residual_rms_V"] = nl.fit.residual_rms_V;
      n["filtered_delta_u_rms_V"] = nl.fit.filtered_delta_u_rms_V;
      n["condition_number"] = nl.fit.condition_number;
      n["final"] = gains_json(nl.final_pid.gains);
      n["final_usable"] = nl.usable();
    }
    if (p3 && p3->nonlinear_e_rms_um >= 0) n["alone_on_reference_e_rms_um"] = p3->nonlinear_e_rms_um;
    j["nonlinear_equivalent"] = n;
  }
  if (t.delay_compensated_fit) {
    auto d = fit_json(*t.delay_compensated_fit);
    d["delay_samples"] = t.delay_samples;
    j["delay_compensated_fit"] = d;
  }
}

// Phase 2's line for the fits beyond the thesis' ("" when the run has none).
std::string phase2_extra(const PidTuning& t) {
  std::string out;
  char b[320];
  if (t.nonlinear) {
    const auto& nl = *t.nonlinear;
    if (nl.fit.status == learning::PidFitStatus::kOk) {
      std::snprintf(b, sizeof b,
                    "; nonlinear equivalent: PID2 = (%.4g, %.4g, %.4g), Coulomb %.4g V, ripple %.4g V (first harmonic), "
                    "residual %.3g of %.3g V rms (linear %.3g): %s",
                    nl.fit.pid2.kp_V_per_um, nl.fit.pid2.ki_V_per_um_s, nl.fit.pid2.kd_V_s_per_um, nl.fit.coefficients_V[0],
                    nl.terms.ripple_harmonics > 0 ? std::hypot(nl.fit.coefficients_V[1], nl.fit.coefficients_V[2]) : 0.0,
                    nl.fit.residual_rms_V, nl.fit.filtered_delta_u_rms_V, t.fit.residual_rms_V,
                    nl.usable() ? "usable" : "not usable (a negative gain)");
      out += b;
    } else {
      out += "; nonlinear equivalent: fit refused (ill-conditioned or bad record)";
    }
  }
  if (t.delay_compensated_fit && t.delay_compensated_fit->status == learning::PidFitStatus::kOk) {
    const auto& f = *t.delay_compensated_fit;
    std::snprintf(b, sizeof b,
                  "; with the %d-sample delay compensated, e(k + N): PID2 = (%.4g, %.4g, %.4g), residual %.3g of %.3g V "
                  "rms (uncompensated %.3g)",
                  t.delay_samples, f.pid2.kp_V_per_um, f.pid2.ki_V_per_um_s, f.pid2.kd_V_s_per_um, f.residual_rms_V,
                  f.filtered_delta_u_rms_V, t.fit.residual_rms_V);
    out += b;
  }
  return out;
}

// Section 4.3's compromise quantified: the learner's own last trial against its linear and
// nonlinear equivalents, each alone on x_d.
std::string nonlinear_line(const PidTuning& t, const Phase3& p) {
  char b[320];
  const bool usable = t.nonlinear && t.nonlinear->usable();
  std::snprintf(b, sizeof b,
                "PID tuner, nonlinear equivalent (%s): alone on x_d e_rms %.3f um; the learner's last trial %.3f um, "
                "the linear PID alone %.3f um",
                usable ? "PID_eq + Coulomb + ripple terms" : "not usable: PID1 again, no terms", p.nonlinear_e_rms_um,
                p.learner_e_rms_um, p.tuned_e_rms_um);
  return b;
}

}  // namespace

std::string write_tuning(const std::string& dir, const PidTuning& t, const Phase3* p3) {
  nlohmann::ordered_json j;
  const bool ok = t.fit.status == learning::PidFitStatus::kOk;
  j["pid1"] = gains_json(t.pid1);
  j["fit_ok"] = ok;
  char line[256];
  if (ok) {
    j["pid2"] = gains_json(t.fit.pid2);
    j["residual_rms_V"] = t.fit.residual_rms_V;
    j["filtered_delta_u_rms_V"] = t.fit.filtered_delta_u_rms_V;
    j["final"] = gains_json(t.final_pid.gains);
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
  add_equivalents(j, t, p3);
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
    j["validated_gains"] = gains_json(t.validated());
    j["on_reference"] = {{"pid1_e_rms_um", p3->pid1_e_rms_um}, {"tuned_e_rms_um", p3->tuned_e_rms_um}};
    if (p3->learner_e_rms_um >= 0) j["on_reference"]["learner_last_trial_e_rms_um"] = p3->learner_e_rms_um;
    if (p3->nonlinear_e_rms_um >= 0) j["on_reference"]["nonlinear_e_rms_um"] = p3->nonlinear_e_rms_um;
    j["steps"] = {{"pid1", steps(p3->pid1_steps)}, {"tuned", steps(p3->tuned_steps)}};
    if (!dir.empty()) write_file_atomically(dir + "/pid_tuning.json", j.dump(2) + "\n");
    return p3->nonlinear_e_rms_um >= 0 ? nonlinear_line(t, *p3) : phase3_line(t, *p3);
  }
  if (!dir.empty()) write_file_atomically(dir + "/pid_tuning.json", j.dump(2) + "\n");
  return line + phase2_extra(t);
}

}  // namespace iterum::supervisor
