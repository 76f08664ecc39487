#include "supervisor/experiment.hpp"

#include <cmath>

#include "supervisor/identification.hpp"
#include "supervisor/report.hpp"
#include "supervisor/reproduction.hpp"

namespace iterum::supervisor {

Experiment::Experiment(const config::ExperimentConfig& cfg, const std::string& out_dir, std::FILE* progress)
    : cfg_(cfg), progress_(progress) {
  if (!out_dir.empty()) writer_ = std::make_unique<ResultsWriter>(out_dir, cfg);
  if (cfg.learning.has_ilc()) ilc_.emplace(cfg.learning.gain, cfg.learning.shift_steps);
  if (cfg.learning.law == config::LearningLaw::kRepetitiveControl) {
    const int period = cfg.samples_per_trial() - 1;  // T: the last sample opens the next period
    const int assumed = static_cast<int>(std::lround(cfg.learning.rc.assumed_delay_s / cfg.sample_time_s));
    rc_.emplace(cfg.learning.rc.usual ? learning::RepetitiveControl::usual(cfg.learning.rc.gain, period)
                                      : learning::RepetitiveControl::delay_compensating(cfg.learning.rc.gain, period,
                                                                                        assumed));
  }
  if (cfg.learning.law == config::LearningLaw::kPredictiveIlc) {
    const auto& pr = cfg.learning.predictive;
    plant::LtiPlantOptions o;
    o.input_delay_s = pr.nominal.input_delay_s;
    const plant::LtiPlant nominal(pr.nominal.model, cfg.sample_time_s, o);
    const plant::StateSpace d = nominal.delay_free_realisation();  // discrete, delay as states
    Eigen::VectorXd g(cfg.samples_per_trial());
    nominal.markov_parameters(g);
    relative_degree_ = 0;
    while (relative_degree_ < g.size() && std::abs(g[relative_degree_]) <= 1e-12 * g.cwiseAbs().maxCoeff()) {
      ++relative_degree_;
    }
    if (relative_degree_ == 0 || relative_degree_ >= cfg.samples_per_trial()) {
      throw std::invalid_argument("predictive ILC: the nominal model's relative degree does not fit the trial");
    }
    learning::LiftedModelOptions lo;
    lo.relative_degree = relative_degree_;
    lo.build_dense = !pr.riccati;
    lifted_.emplace(learning::LiftedModel::time_invariant(d.A, Eigen::MatrixXd(d.B), Eigen::MatrixXd(d.C),
                                                          Eigen::MatrixXd::Constant(1, 1, d.D),
                                                          cfg.samples_per_trial() - relative_degree_, lo));
    const auto solver = pr.riccati ? learning::PredictiveIlcSolver::kRiccati : learning::PredictiveIlcSolver::kDense;
    if (pr.observer_gain > 0) {
      pilc_observer_.emplace(*lifted_, pr.horizon, pr.gamma, pr.observer_gain, solver);
    } else {
      pilc_.emplace(*lifted_, pr.horizon, pr.gamma, solver);
    }
  }
  issued_[0] = initial_update();
}

roles::LearningUpdate Experiment::initial_update() const {
  roles::LearningUpdate u;
  u.apply_to_trial = 1;
  u.based_on_trial = 0;
  if (rc_ && cfg_.learning.rc.initial_input_is_reference) {
    // Section 5.4's first cycle: the reference itself as the input (its figures imply it).
    const auto xd = roles::desired_trajectory(cfg_);
    u.feedforward_V.resize(static_cast<Eigen::Index>(xd.size()));
    for (std::size_t k = 0; k < xd.size(); ++k) u.feedforward_V[static_cast<Eigen::Index>(k)] = xd[k].position_m;
  }
  return u;
}

Eigen::VectorXd Experiment::applied_feedforward(const roles::TrialData& d) const {
  const auto it = issued_.find(d.applied_update_trial);
  if (it != issued_.end() && it->second.feedforward_V.size() == d.samples()) return it->second.feedforward_V;
  return Eigen::VectorXd::Zero(d.samples());
}

TrialSummary Experiment::record(const roles::TrialData& d) {
  TrialSummary s;
  s.trial = d.trial;
  s.metrics = learning::tracking_metrics(d.error_m() * cfg_.output.scale);
  s.lag_trials = d.trial - 1 - d.applied_update_trial;  // 0 when learning keeps up
  s.held_actuations = d.held_actuations;
  s.limits = d.limits;
  s.wall_time_s = d.wall_time_s;
  if (d.estimates.rows() > 0) s.final_estimates = d.estimates.row(d.estimates.rows() - 1).transpose();
  trials_.push_back(s);
  if (writer_) writer_->write_trial(d, s);
  if (progress_) {
    const char* unit = cfg_.output.unit == "1" ? "" : cfg_.output.unit.c_str();  // "1": the plant's own unit
    std::fprintf(progress_, "trial %3d/%d  e_max = %9.4f %s  e_rms = %9.4f %s", s.trial, cfg_.trials, s.metrics.e_max,
                 unit, s.metrics.e_rms, unit);
    if (cfg_.timing == config::TimingMode::kRealtime) {
      std::fprintf(progress_, "  lag = %d  held = %d", s.lag_trials, s.held_actuations);
    }
    std::fprintf(progress_, "\n");
    std::fflush(progress_);
  }
  if (cfg_.task == config::Task::kTunePid) {
    // Phase 2 after the ILC trials; phase 3's figures from the three validation trials.
    const int ilc = cfg_.tuning.ilc_trials;
    std::string line;
    if (d.trial == ilc) {
      tuning_ = tune_pid(cfg_, d);
      line = write_tuning(writer_ ? writer_->dir() : "", *tuning_);
    } else if (d.trial == ilc + 1) {
      phase3_.pid1_e_rms_um = trials_.front().metrics.e_rms;
      phase3_.tuned_e_rms_um = s.metrics.e_rms;
    } else if (d.trial == ilc + 2) {
      phase3_.pid1_steps = step_metrics(cfg_.tuning, cfg_.sample_time_s, d);
    } else if (d.trial == ilc + 3 && tuning_) {
      phase3_.tuned_steps = step_metrics(cfg_.tuning, cfg_.sample_time_s, d);
      line = write_tuning(writer_ ? writer_->dir() : "", *tuning_, &phase3_);
    }
    if (progress_ && !line.empty()) {
      std::fprintf(progress_, "%s\n", line.c_str());
      std::fflush(progress_);
    }
  }
  if (cfg_.task == config::Task::kIdentifyRipple) {
    const std::string line =
        write_identification(writer_ ? writer_->dir() : "", identify_ripple(cfg_.identification, cfg_.sample_time_s, d));
    if (progress_) {
      std::fprintf(progress_, "%s\n", line.c_str());
      std::fflush(progress_);
    }
  }
  return s;
}

std::optional<roles::LearningUpdate> Experiment::learn(const roles::TrialData& d, int apply_to_trial,
                                                       std::string* why) {
  // The guard's bound on the error: a trial beyond it condemns the update applied in it;
  // learning then stops for the rest of the run (a law that diverged once will again).
  if (!trials_.empty() && trials_.front().metrics.e_rms > 0.0) {
    const double growth = learning::tracking_metrics(d.error_m()).e_rms * cfg_.output.scale / trials_.front().metrics.e_rms;
    if (growth > cfg_.learning.guard.max_error_growth && !learning_suspended_) {
      learning_suspended_ = true;
      char b[160];
      std::snprintf(b, sizeof b, "e_RMS grew to %.3g times trial 1's (limit %g): learning stops", growth,
                    cfg_.learning.guard.max_error_growth);
      guard_events_.push_back({d.trial, b});
      if (progress_) {
        std::fprintf(progress_, "learning guard: trial %d: %s; the update applied before it stays\n", d.trial, b);
        std::fflush(progress_);
      }
    } else if (!learning_suspended_) {
      const auto it = issued_.find(d.applied_update_trial);
      good_ = d.applied_update_trial == 0 ? initial_update() : it != issued_.end() ? it->second : good_;
    }
  }
  if (learning_suspended_) {
    if (why) *why = "learning guard: learning stopped after an error beyond the bound";
    return std::nullopt;
  }
  roles::LearningUpdate u;
  u.apply_to_trial = apply_to_trial;
  u.based_on_trial = d.trial;
  const Eigen::Index n = d.samples();
  auto status = learning::UpdateStatus::kOk;
  if (cfg_.task == config::Task::kTunePid && d.trial >= cfg_.tuning.ilc_trials) {
    // Phase 3 (no ILC): the tuned PID alone on x_d, then PID1 and the tuned PID on steps.
    if (!tuning_) {
      if (why) *why = "no PID fit to validate";
      return std::nullopt;
    }
    const int step = d.trial - cfg_.tuning.ilc_trials;  // 0, 1, 2
    const learning::PidTheta g = step == 1 ? tuning_->pid1 : tuning_->validated();
    u.pid_gains = Eigen::Vector3d(g.kp_V_per_um, g.ki_V_per_um_s, g.kd_V_s_per_um);
    if (step >= 1) u.reference_m = step_sequence_m(cfg_.tuning, cfg_.sample_time_s, n);
    issued_[d.trial] = u;
    return u;
  }
  if (ilc_ && cfg_.learning.target == config::LearningTarget::kReference) {
    u.reference_offset_m.resize(n);  // (3.8) on the reference offset actually applied
    status = ilc_->update(d.reference_offset_m, d.error_m(), u.reference_offset_m);
  } else if (ilc_) {
    u.feedforward_V.resize(n);  // the same law on the learned input
    status = ilc_->update(applied_feedforward(d), d.error_m(), u.feedforward_V);
  } else if (pilc_ || pilc_observer_) {
    // (6.20): u_{i+1} = u_i + L e_i on the lifted window; samples past it keep the last input.
    const Eigen::Index len = n - relative_degree_;
    const Eigen::VectorXd u_i = applied_feedforward(d).head(len);
    const Eigen::VectorXd e_i = d.error_m().segment(relative_degree_, len);
    Eigen::VectorXd next(len);
    status = pilc_ ? pilc_->update(u_i, e_i, next) : pilc_observer_->update(u_i, e_i, next);
    if (status == learning::UpdateStatus::kOk) {
      u.feedforward_V = Eigen::VectorXd::Constant(n, next[len - 1]);
      u.feedforward_V.head(len) = next;
    }
  } else if (rc_) {
    // (5.3): u_{i+1} from u_{i-1}, e_{i-1} and e_i; e_i(1..T) are samples 1..N of the trial.
    const Eigen::Index t = n - 1;
    const Eigen::VectorXd e_i = d.error_m().tail(t);
    const Eigen::VectorXd u_i = applied_feedforward(d).head(t);
    if (rc_input_two_back_.size() != t) {  // first boundary: u_{-1} = u_0, e_{-1} = 0
      rc_input_two_back_ = u_i;
      rc_error_two_back_.setZero(t);
    }
    Eigen::VectorXd next(t);
    status = rc_->update(rc_input_two_back_, rc_error_two_back_, e_i, next);
    if (status == learning::UpdateStatus::kOk) {
      rc_input_two_back_ = u_i;
      rc_error_two_back_ = e_i;
      u.feedforward_V.resize(n);
      u.feedforward_V.head(t) = next;
      u.feedforward_V[t] = next[t - 1];  // sample N is the next period's first: never applied
    }
  }
  if (status != learning::UpdateStatus::kOk) {
    if (why) *why = status == learning::UpdateStatus::kNonFinite ? "non-finite samples" : "wrong record length";
    return std::nullopt;
  }
  if (const std::string g = guard(d, u); !g.empty()) {
    guard_events_.push_back({d.trial, g});
    if (progress_) {
      std::fprintf(progress_, "learning guard: trial %d's update not applied (%s); the last good update stays\n",
                   d.trial, g.c_str());
      std::fflush(progress_);
    }
    if (why) *why = "learning guard: " + g;
    return std::nullopt;
  }
  issued_[d.trial] = u;
  while (!issued_.empty() && issued_.begin()->first + 8 < d.trial) issued_.erase(issued_.begin());
  return u;
}

std::string Experiment::guard(const roles::TrialData& d, const roles::LearningUpdate& u) const {
  char b[200];
  for (const auto* v : {&u.reference_offset_m, &u.feedforward_V, &u.reference_m, &u.pid_gains}) {
    if (!v->allFinite()) return "non-finite values";
  }
  const auto& lim = cfg_.plant.limits;
  if (lim.end_stops && u.reference_offset_m.size() == d.samples()) {
    const Eigen::VectorXd& base = u.reference_m.size() == d.samples() ? u.reference_m : d.reference_m;
    const Eigen::VectorXd r = base + u.reference_offset_m;
    if (r.minCoeff() <= lim.end_stop_low_m || r.maxCoeff() >= lim.end_stop_high_m) {
      std::snprintf(b, sizeof b, "the reference would reach [%.4g, %.4g] m, the end stops are at [%g, %g] m", r.minCoeff(),
                    r.maxCoeff(), lim.end_stop_low_m, lim.end_stop_high_m);
      return b;
    }
  }
  if (u.feedforward_V.size() > 0 && u.feedforward_V.cwiseAbs().maxCoeff() > lim.input_max) {
    std::snprintf(b, sizeof b, "the input would reach %.4g, the limit is %g", u.feedforward_V.cwiseAbs().maxCoeff(),
                  lim.input_max);
    return b;
  }
  return "";
}

roles::LearningUpdate Experiment::last_good_update(int apply_to_trial) const {
  roles::LearningUpdate u = good_ ? *good_ : initial_update();
  u.apply_to_trial = apply_to_trial;
  return u;
}

void Experiment::finish(const std::string& mode, double wall_time_s, const std::string& status) {
  if (!writer_) return;
  writer_->set_guard_events(guard_events_);
  writer_->write_summary(mode, wall_time_s, status);
  // Plots and report.md/html from the files just written; a missing gnuplot only warns.
  write_report(writer_->dir(), report_inputs(writer_->dir(), cfg_.thesis, &cfg_));
}

}  // namespace iterum::supervisor
