#include "supervisor/experiment.hpp"

#include "supervisor/convergence.hpp"

#include <algorithm>
#include <cmath>

#include "core/log.hpp"
#include "supervisor/archive.hpp"
#include "supervisor/identification.hpp"
#include "supervisor/report.hpp"
#include "supervisor/reproduction.hpp"

namespace iterum::supervisor {

void LogObserver::trial_recorded(const TrialSummary& s) {
  if (!log::enabled(log::Level::kInfo)) return;
  const char* unit = cfg_.output.unit == "1" ? "" : cfg_.output.unit.c_str();  // "1": the plant's own unit
  char b[200];
  int n = std::snprintf(b, sizeof b, "trial %3d/%d  e_max = %9.4f %s  e_rms = %9.4f %s", s.trial, cfg_.trials,
                        s.metrics.e_max, unit, s.metrics.e_rms, unit);
  if (cfg_.timing == config::TimingMode::kRealtime && n > 0 && static_cast<std::size_t>(n) < sizeof b) {
    std::snprintf(b + n, sizeof b - static_cast<std::size_t>(n), "  lag = %d  held = %d", s.lag_trials, s.held_actuations);
  }
  log::info("{}", b);
}

void LogObserver::guard_event(const GuardEvent&, const std::string& text) { result(text); }

void LogObserver::result(const std::string& text) { log::info("{}", text); }

Experiment::Experiment(const config::ExperimentConfig& cfg, const std::string& out_dir, ExperimentObserver* observer)
    : cfg_(cfg), observer_(observer), law_(make_learning_law(cfg)) {
  if (!out_dir.empty()) writer_ = std::make_unique<ResultsWriter>(out_dir, cfg);
  issued_[0] = initial_update();
}

roles::LearningUpdate Experiment::initial_update() const {
  roles::LearningUpdate u = law_ ? law_->initial_update() : roles::LearningUpdate{};
  u.apply_to_trial = 1;
  u.based_on_trial = 0;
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
  s.metrics = learning::tracking_metrics(d.error_m() * cfg_.output.scale);  // every axis'
  if (d.axes > 1) {
    const Eigen::Index n = d.samples_per_axis();
    for (int a = 0; a < d.axes; ++a) {
      s.axis_metrics.push_back(learning::tracking_metrics(
          (d.reference_m.segment(a * n, n) - d.position_m.segment(a * n, n)) * cfg_.output.scale));
    }
    if (cfg_.synchronised()) {  // e1 - e2 = y2 - y1 less the references' difference
      const Eigen::VectorXd e = d.error_m();
      s.sync_metrics = learning::tracking_metrics((e.head(n) - e.tail(n)) * cfg_.output.scale);
    }
  }
  s.lag_trials = d.trial - 1 - d.applied_update_trial;  // 0 when learning keeps up
  s.held_actuations = d.held_actuations;
  s.limits = d.limits;
  s.wall_time_s = d.wall_time_s;
  if (law_ && *law_->rollout(d.trial)) {
    // A trial run after learning stopped held the last good update, whatever its role was to be.
    s.rollout = learning_suspended_ ? "held" : law_->rollout(d.trial);
  }
  if (d.estimates.rows() > 0) s.final_estimates = d.estimates.row(d.estimates.rows() - 1).transpose();
  trials_.push_back(s);
  if (writer_) writer_->write_trial(d, s);
  if (observer_) observer_->trial_recorded(s);
  const std::string dir = writer_ ? writer_->dir() : "";
  std::string line = law_ ? law_->recorded({d, applied_feedforward(d)}, trials_, dir) : "";
  if (cfg_.task == config::Task::kIdentifyRipple) {
    line = write_identification(dir, identify_ripple(cfg_.identification, cfg_.sample_time_s, d));
  }
  if (observer_ && !line.empty()) observer_->result(line);
  return s;
}

void Experiment::guard_event(int trial, const std::string& reason, const std::string& text) {
  guard_events_.push_back({trial, reason});
  if (observer_) observer_->guard_event(guard_events_.back(), text);
}

std::optional<roles::LearningUpdate> Experiment::learn(const roles::TrialData& d, int apply_to_trial,
                                                       std::string* why) {
  // A real-time trial in which the plant held more than 1 % of its actuations (they came
  // late: a stalled host or link) measured the transport, not the law: it is neither
  // learned from nor judged (one such hiccup used to stop learning for the whole run).
  if (const int late = d.held_actuations; late > std::max<Eigen::Index>(1, d.samples_per_axis() / 100)) {
    char b[200];
    std::snprintf(b, sizeof b, "trial %d: %d of %ld actuations held (late): its error is the transport's, not the "
                  "law's; not learned from, not judged", d.trial, late, static_cast<long>(d.samples_per_axis()));
    if (observer_) observer_->result(b);
    if (why) *why = b;
    return std::nullopt;
  }
  // The guard's bound on the error: a trial beyond it condemns the update applied in it;
  // learning then stops for the rest of the run (a law that diverged once will again).
  if (!trials_.empty() && trials_.front().metrics.e_rms > 0.0 && (!law_ || law_->judged_by_guard(d.trial))) {
    const double growth = learning::tracking_metrics(d.error_m()).e_rms * cfg_.output.scale / trials_.front().metrics.e_rms;
    if (growth > cfg_.learning.guard.max_error_growth && !learning_suspended_) {
      learning_suspended_ = true;
      char b[160];
      std::snprintf(b, sizeof b, "e_RMS grew to %.3g times trial 1's (limit %g): learning stops", growth,
                    cfg_.learning.guard.max_error_growth);
      guard_event(d.trial, b,
                  "learning guard: trial " + std::to_string(d.trial) + ": " + b + "; the update applied before it stays");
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
  if (law_) {
    const Eigen::VectorXd applied = applied_feedforward(d);
    switch (law_->update({d, applied}, u, why)) {
      case LearningLaw::Outcome::kRejected: return std::nullopt;
      case LearningLaw::Outcome::kValidation: issued_[d.trial] = u; return u;  // prescribed, not learned
      case LearningLaw::Outcome::kProbe:  // prescribed too, but the plant's limits still hold
        if (const std::string g = guard(d, u); !g.empty()) {
          learning_suspended_ = true;
          guard_event(d.trial, "probe rollout refused: " + g + ": learning stops",
                      "learning guard: trial " + std::to_string(d.trial) + "'s probe rollout not applied (" + g +
                          "): learning stops; the last good update stays");
          if (why) *why = "learning guard: " + g;
          return std::nullopt;
        }
        issued_[d.trial] = u;
        return u;
      case LearningLaw::Outcome::kLearned: break;
    }
  }
  if (const std::string g = guard(d, u); !g.empty()) {
    guard_event(d.trial, g,
                "learning guard: trial " + std::to_string(d.trial) + "'s update not applied (" + g +
                    "); the last good update stays");
    if (why) *why = "learning guard: " + g;
    return std::nullopt;
  }
  issued_[d.trial] = u;
  while (!issued_.empty() && issued_.begin()->first + 8 < d.trial) issued_.erase(issued_.begin());
  return u;
}

std::string Experiment::guard(const roles::TrialData& d, const roles::LearningUpdate& u) const {
  for (const auto* v : {&u.reference_offset_m, &u.feedforward_V, &u.reference_m, &u.pid_gains}) {
    if (!v->allFinite()) return "non-finite values";
  }
  if (d.axes == 1) return guard_axis(cfg_, d, u);
  for (int a = 0; a < d.axes; ++a) {
    const std::string g = guard_axis(cfg_.axis(a), roles::axis_slice(d, a), roles::axis_slice(u, a, d.axes));
    if (!g.empty()) return "axis " + cfg_.axis(a).axis_name + ": " + g;
  }
  return "";
}

// One axis against its own limits.
std::string Experiment::guard_axis(const config::ExperimentConfig& axis, const roles::TrialData& d,
                                   const roles::LearningUpdate& u) {
  char b[200];
  const auto& lim = axis.plant.limits;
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
  // The law's condition against frequency, for the report's plot (the run's own model).
  write_convergence_condition(writer_->dir(), check_convergence(cfg_));
  // Plots and report.md/html from the files just written; a missing gnuplot only warns.
  write_report(writer_->dir(), report_inputs(writer_->dir(), cfg_.thesis, &cfg_));
  write_archive(writer_->dir());  // run.mat, last: from every file above
}

}  // namespace iterum::supervisor
