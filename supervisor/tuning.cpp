#include "supervisor/tuning.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "supervisor/results.hpp"

namespace iterum::supervisor {

PidTuning tune_pid(const config::ExperimentConfig& cfg, const roles::TrialData& d) {
  PidTuning t;
  const auto& g = cfg.controller.gains;
  t.pid1 = {g.kp_V_per_um, g.ki_V_per_um_s, g.kd_V_s_per_um};
  const Eigen::Index n = d.samples();
  Eigen::VectorXd e_um(n), delta_u_V(n);
  learning::PidController pid1(g, cfg.sample_time_s);  // PID1 on the error to x_d alone
  for (Eigen::Index k = 0; k < n; ++k) {
    e_um[k] = (d.reference_m[k] - d.position_m[k]) * 1e6;
    delta_u_V[k] = d.control_V[k] - d.feedforward_V[k] - pid1.update(d.reference_m[k], d.position_m[k]).voltage_V;
  }
  learning::PidAutotunerConfig ac;
  ac.sample_time_s = cfg.sample_time_s;
  t.fit = learning::PidAutotuner(ac).fit(e_um, delta_u_V);
  if (t.fit.status == learning::PidFitStatus::kOk) t.final_pid = learning::combine_pid1_pid2(t.pid1, t.fit.pid2);
  return t;
}

std::string write_tuning(const std::string& dir, const PidTuning& t) {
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
    std::snprintf(line, sizeof line, "PID2 = (%.4f, %.4f, %.5f), final PID = (%.4f, %.4f, %.5f)%s",
                  t.fit.pid2.kp_V_per_um, t.fit.pid2.ki_V_per_um_s, t.fit.pid2.kd_V_s_per_um,
                  t.final_pid.gains.kp_V_per_um, t.final_pid.gains.ki_V_per_um_s, t.final_pid.gains.kd_V_s_per_um,
                  usable ? "" : "  (a negative gain: not usable as it stands)");
  } else {
    std::snprintf(line, sizeof line, "PID2 fit refused (ill-conditioned or bad record)");
  }
  if (!dir.empty()) write_file_atomically(dir + "/pid_tuning.json", j.dump(2) + "\n");
  return line;
}

}  // namespace iterum::supervisor
