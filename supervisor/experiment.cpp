#include "supervisor/experiment.hpp"

#include "supervisor/identification.hpp"

namespace iterum::supervisor {

Experiment::Experiment(const config::ExperimentConfig& cfg, const std::string& out_dir, std::FILE* progress)
    : cfg_(cfg), progress_(progress) {
  if (!out_dir.empty()) writer_ = std::make_unique<ResultsWriter>(out_dir, cfg);
  if (cfg.learning.has_ilc()) ilc_.emplace(cfg.learning.gain, cfg.learning.shift_steps);
}

roles::LearningUpdate Experiment::initial_update() const {
  roles::LearningUpdate u;
  u.apply_to_trial = 1;
  u.based_on_trial = 0;
  return u;
}

TrialSummary Experiment::record(const roles::TrialData& d) {
  TrialSummary s;
  s.trial = d.trial;
  s.metrics = learning::tracking_metrics(d.error_m() * cfg_.output.scale);
  s.lag_trials = d.trial - 1 - d.applied_update_trial;  // 0 when learning keeps up
  s.held_actuations = d.held_actuations;
  s.wall_time_s = d.wall_time_s;
  if (d.estimates.rows() > 0) s.final_estimates = d.estimates.row(d.estimates.rows() - 1).transpose();
  trials_.push_back(s);
  if (writer_) writer_->write_trial(d, s);
  if (progress_) {
    std::fprintf(progress_, "trial %3d/%d  e_max = %9.4f %s  e_rms = %9.4f %s", s.trial, cfg_.trials, s.metrics.e_max,
                 cfg_.output.unit.c_str(), s.metrics.e_rms, cfg_.output.unit.c_str());
    if (cfg_.timing == config::TimingMode::kRealtime) {
      std::fprintf(progress_, "  lag = %d  held = %d", s.lag_trials, s.held_actuations);
    }
    std::fprintf(progress_, "\n");
    std::fflush(progress_);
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
                                                       std::string* why) const {
  roles::LearningUpdate u;
  u.apply_to_trial = apply_to_trial;
  u.based_on_trial = d.trial;
  if (!ilc_) return u;  // law: none
  u.reference_offset_m.resize(d.samples());
  const auto status = ilc_->update(d.reference_offset_m, d.error_m(), u.reference_offset_m);
  if (status != learning::UpdateStatus::kOk) {
    if (why) *why = status == learning::UpdateStatus::kNonFinite ? "non-finite samples" : "wrong record length";
    return std::nullopt;
  }
  return u;
}

void Experiment::finish(const std::string& mode, double wall_time_s, const std::string& status) {
  if (writer_) writer_->write_summary(mode, wall_time_s, status);
}

}  // namespace iterum::supervisor
