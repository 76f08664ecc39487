#include "core/roles.hpp"

#include "core/plants.hpp"

#include <cmath>
#include <stdexcept>

namespace iterum::roles {

PlantRole::PlantRole(const config::ExperimentConfig& cfg)
    : limits_(cfg.plant.limits),
      plant_(plants::make_plant(cfg)),
      noise_(cfg.plant.noise),
      initial_error_(cfg.plant.initial_state_error),
      output_disturbance_(cfg.plant.output_disturbance),
      input_disturbance_(cfg.plant.input_disturbance),
      sample_time_s_(cfg.sample_time_s),
      reset_(cfg.plant.reset_between_trials) {
  reset_state();
}

PlantRole::PlantRole(const PlantRole& o)
    : limits_(o.limits_),
      counts_(o.counts_),
      plant_(o.plant_->clone()),
      noise_(o.noise_),
      initial_error_(o.initial_error_),
      output_disturbance_(o.output_disturbance_),
      input_disturbance_(o.input_disturbance_),
      sample_time_s_(o.sample_time_s_),
      sample_(o.sample_),
      reset_(o.reset_),
      started_(o.started_) {}

PlantRole& PlantRole::operator=(const PlantRole& o) {
  if (this != &o) *this = PlantRole(o);
  return *this;
}

void PlantRole::reset_state() {
  // initial_error_.measure(x) is x plus the configured spread (x itself when none).
  plant_->reset(initial_error_);
  sample_ = 0;  // a repetitive disturbance repeats with the trial when the plant does
}

void PlantRole::begin_trial(int /*trial*/) {
  if (reset_ && started_) reset_state();
  started_ = true;
  counts_ = {};
}

namespace {
double sinusoid(const config::Disturbance& d, long sample, double h) {
  return d.amplitude == 0.0 ? 0.0 : d.amplitude * std::sin(d.frequency_rad_s * static_cast<double>(sample) * h);
}
}  // namespace

double PlantRole::measure_m() {
  return noise_.measure(plant_->output() + sinusoid(output_disturbance_, sample_, sample_time_s_));
}

void PlantRole::apply(double control_V) {
  double u = control_V + sinusoid(input_disturbance_, sample_, sample_time_s_);
  bool saturated = false;
  if (std::abs(u) > limits_.input_max) {  // the amplifier's rail
    u = std::copysign(limits_.input_max, u);
    saturated = true;
  }
  plant_->step(u);
  if (saturated || plant_->drive_limited()) ++counts_.saturated;
  if (limits_.end_stops) enforce_end_stops();
  ++sample_;
}

// A hard stop: the axis halts where the stop is (no bounce), and pushing on stays there.
void PlantRole::enforce_end_stops() {
  double x = 0.0, v = 0.0;
  if (!plant_->motion(x, v)) return;
  if (x <= limits_.end_stop_low_m && v <= 0.0) {
    plant_->stop_at(limits_.end_stop_low_m);
  } else if (x >= limits_.end_stop_high_m && v >= 0.0) {
    plant_->stop_at(limits_.end_stop_high_m);
  } else {
    return;
  }
  ++counts_.end_stop;
}

ControllerRole::ControllerRole(const config::ExperimentConfig& cfg)
    : n_(cfg.samples_per_trial()), pid_(cfg.controller.gains, cfg.sample_time_s) {
  desired_ = desired_trajectory(cfg);
  record_.reference_m.resize(n_);
  model_feedforward_V_.setZero(n_);
  for (int k = 0; k < n_; ++k) {
    const auto& p = desired_[static_cast<std::size_t>(k)];
    record_.reference_m[k] = p.position_m;
    if (cfg.controller.feedforward == config::FeedforwardType::kInverseModel) {
      model_feedforward_V_[k] =
          learning::inverse_model_feedforward_V(cfg.controller.feedforward_model, p.velocity_m_s, p.acceleration_m_s2);
    }
  }
  if (cfg.controller.feedforward == config::FeedforwardType::kAdaptiveRipple) {
    adaptive_.emplace(cfg.controller.adaptive);
    record_.estimates.setZero(n_, 4);
  }
  if (cfg.learning.has_rbf()) {
    learning::RbfParameters p;
    p.centres = cfg.learning.rbf.centres;
    p.period_s = cfg.period_s();
    p.spread_s = cfg.learning.rbf.spread_s;
    p.gain = cfg.learning.rbf.gain;
    rbf_.emplace(p, cfg.sample_time_s, n_);
  }
  learned_feedforward_V_.setZero(n_);
  record_.reference_offset_m.setZero(n_);
  record_.rbf_offset_m.setZero(n_);
  record_.position_m.setZero(n_);
  record_.feedback_V.setZero(n_);
  record_.feedforward_V.setZero(n_);
  record_.control_V.setZero(n_);
}

std::vector<learning::TrajectoryPoint> desired_trajectory(const config::ExperimentConfig& cfg) {
  const auto& t = cfg.trajectory;
  const double period = cfg.period_s();
  const learning::MinimumJerkTrajectory jerk(t.start_m, t.distance_m, t.move_time_s > 0 ? t.move_time_s : 1.0,
                                             t.return_to_start);
  const learning::ConstantVelocityTrajectory jog(t.start_m, t.velocity_m_s, period);
  const learning::SinusoidTrajectory wave(t.start_m, t.amplitude, period, t.phase_rad);
  std::vector<learning::TrajectoryPoint> out(static_cast<std::size_t>(cfg.samples_per_trial()));
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double time_s = static_cast<double>(k) * cfg.sample_time_s;
    switch (t.type) {
      case config::TrajectoryType::kMinimumJerk: out[k] = jerk.at(time_s); break;
      case config::TrajectoryType::kSinusoid: out[k] = wave.at(time_s); break;
      case config::TrajectoryType::kConstantVelocity: out[k] = jog.at(time_s); break;
      case config::TrajectoryType::kStep:  // a set-point (section 6.4), compared by sample index
        out[k] = {t.start_m + (k >= static_cast<std::size_t>(std::lround(t.step_time_s / cfg.sample_time_s)) ? t.amplitude : 0.0),
                  0.0, 0.0};
        break;
    }
  }
  return out;
}

std::vector<std::string> estimate_names(const config::ExperimentConfig& cfg) {
  if (cfg.controller.feedforward != config::FeedforwardType::kAdaptiveRipple) return {};
  return {"a_per_s", "b_m_per_V_s2", "A1_m_per_s2", "A2_m_per_s2"};  // θ̂ of section 2.4.2
}

bool update_fits(const LearningUpdate& u, Eigen::Index n) {
  return (u.reference_offset_m.size() == 0 || u.reference_offset_m.size() == n) &&
         (u.feedforward_V.size() == 0 || u.feedforward_V.size() == n) &&
         (u.reference_m.size() == 0 || u.reference_m.size() == n) &&
         (u.pid_gains.size() == 0 || (u.pid_gains.size() == 3 && (u.pid_gains.array() >= 0).all()));
}

void ControllerRole::begin_trial(int trial, const LearningUpdate& update) {
  if (!update_fits(update, n_)) throw std::invalid_argument("ControllerRole: learning update has the wrong length");
  record_.trial = trial;
  record_.applied_update_trial = update.based_on_trial;
  if (update.pid_gains.size() == 3) {
    pid_ = learning::PidController({update.pid_gains[0], update.pid_gains[1], update.pid_gains[2]},
                                   pid_.sample_time_s());
  }
  if (desired_position_m_.size() == 0) desired_position_m_ = record_.reference_m;
  if (update.reference_m.size() == n_) {
    record_.reference_m = update.reference_m;
  } else {
    record_.reference_m = desired_position_m_;
  }
  record_.held_actuations = 0;
  record_.wall_time_s = 0.0;
  if (update.reference_offset_m.size() == n_) {
    record_.reference_offset_m = update.reference_offset_m;  // same size: no allocation
  } else {
    record_.reference_offset_m.setZero();
  }
  if (update.feedforward_V.size() == n_) {
    learned_feedforward_V_ = update.feedforward_V;
  } else {
    learned_feedforward_V_.setZero();
  }
  record_.rbf_offset_m.setZero();
  record_.position_m.setZero();
  record_.feedback_V.setZero();
  record_.feedforward_V.setZero();
  record_.control_V.setZero();
  pid_.reset();
  if (adaptive_) adaptive_->restart_signals();
  previous_control_V_ = 0.0;  // the plant starts the trial at rest
}

void ControllerRole::take_record(TrialData& spare) {
  const auto same = [](const auto& a, const auto& b) { return a.rows() == b.rows() && a.cols() == b.cols(); };
  if (!same(spare.reference_m, record_.reference_m) || !same(spare.reference_offset_m, record_.reference_offset_m) ||
      !same(spare.rbf_offset_m, record_.rbf_offset_m) || !same(spare.position_m, record_.position_m) ||
      !same(spare.feedback_V, record_.feedback_V) || !same(spare.feedforward_V, record_.feedforward_V) ||
      !same(spare.control_V, record_.control_V) || !same(spare.estimates, record_.estimates)) {
    throw std::invalid_argument("ControllerRole::take_record: the spare record has other sizes");
  }
  std::swap(spare, record_);  // Eigen moves its buffers: pointers change hands
}

Eigen::VectorXd ControllerRole::current_estimates() const {
  if (!adaptive_) return {};
  return adaptive_->applied_estimate();
}

double ControllerRole::step(int k, double position_m) {
  if (rbf_) {
    // x_RBF(k) from the weights so far, then (3.6) with this sample's tracking error.
    record_.rbf_offset_m[k] = rbf_->output_at_sample_m(k);
    // Only a non-finite error fails, and the nodes never pass a non-finite measurement.
    (void)rbf_->adapt_at_sample(k, record_.reference_m[k] - position_m);
  }
  double feedforward_V = model_feedforward_V_[k] + learned_feedforward_V_[k];
  if (adaptive_) {
    // (2.18): u_ff from the estimates after this sample's RLS step (2.21)-(2.28).
    const auto out = adaptive_->update(position_m, previous_control_V_, desired_[static_cast<std::size_t>(k)]);
    if (out.status != learning::FeedforwardStatus::kOk) ++feedforward_rejections_;
    feedforward_V += out.total_V();
    record_.estimates.row(k) = adaptive_->applied_estimate().transpose();
  }
  // thesis (3.7)/(3.9): the controller tracks x'_d = x_d + x_ILC + x_RBF
  const double reference = record_.reference_m[k] + record_.reference_offset_m[k] + record_.rbf_offset_m[k];
  const double feedback_V = pid_.update(reference, position_m).voltage_V;
  const double u = feedback_V + feedforward_V;
  record_.position_m[k] = position_m;
  record_.feedback_V[k] = feedback_V;
  record_.feedforward_V[k] = feedforward_V;
  record_.control_V[k] = u;
  previous_control_V_ = u;
  return u;
}

}  // namespace iterum::roles
