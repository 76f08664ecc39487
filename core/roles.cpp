#include "core/roles.hpp"

#include "core/plants.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace iterum::roles {

namespace {
const config::ExperimentConfig& simulated(const config::ExperimentConfig& cfg) {
  if (cfg.plant.external) {
    throw std::invalid_argument("plant.type external: the plant is a drive node of its own (docs/PLANT-PROTOCOL.md), "
                                "not simulated here; run it distributed");
  }
  return cfg;
}
}  // namespace

AxisPlant::AxisPlant(const config::ExperimentConfig& cfg, int axis)
    : axis_(axis),
      limits_(simulated(cfg).plant.limits),
      noise_(cfg.plant.noise),
      initial_error_(cfg.plant.initial_state_error),
      output_disturbance_(cfg.plant.output_disturbance),
      input_disturbance_(cfg.plant.input_disturbance),
      sample_time_s_(cfg.sample_time_s),
      reset_(cfg.plant.reset_between_trials) {}

void AxisPlant::reset(plant::MultiAxisPlant& model) {
  // initial_error_.measure(x) is x plus the configured spread (x itself when none).
  model.reset(axis_, initial_error_);
  sample_ = 0;  // a repetitive disturbance repeats with the trial when the plant does
}

void AxisPlant::begin_trial(plant::MultiAxisPlant& model) {
  if (reset_ && started_) reset(model);
  started_ = true;
  counts_ = {};
}

namespace {
double sinusoid(const config::Disturbance& d, long sample, double h) {
  return d.amplitude == 0.0 ? 0.0 : d.amplitude * std::sin(d.frequency_rad_s * static_cast<double>(sample) * h);
}
}  // namespace

double AxisPlant::measure_m(const plant::MultiAxisPlant& model) {
  return noise_.measure(model.output(axis_) + sinusoid(output_disturbance_, sample_, sample_time_s_));
}

double AxisPlant::limit(double control_V, double& applied) {
  const double d = sinusoid(input_disturbance_, sample_, sample_time_s_);
  double u = control_V + d;
  saturated_ = false;
  applied = control_V;
  if (std::abs(u) > limits_.input_max) {  // the amplifier's rail
    u = std::copysign(limits_.input_max, u);
    saturated_ = true;
    applied = u - d;  // the command as clipped (the disturbance is the world's, not the amplifier's)
  }
  return u;
}

// A hard stop: the axis halts where the stop is (no bounce), and pushing on stays there.
void AxisPlant::after_step(plant::MultiAxisPlant& model) {
  if (saturated_ || model.drive_limited(axis_)) ++counts_.saturated;
  ++sample_;
  double x = 0.0, v = 0.0;
  if (!limits_.end_stops || !model.motion(axis_, x, v)) return;
  if (x <= limits_.end_stop_low_m && v <= 0.0) {
    model.stop_at(axis_, limits_.end_stop_low_m);
  } else if (x >= limits_.end_stop_high_m && v >= 0.0) {
    model.stop_at(axis_, limits_.end_stop_high_m);
  } else {
    return;
  }
  ++counts_.end_stop;
}

namespace {
std::vector<AxisPlant> axis_plants(const config::ExperimentConfig& cfg) {
  std::vector<AxisPlant> out;
  for (int a = 0; a < cfg.axes(); ++a) out.emplace_back(cfg.axis(a), a);
  return out;
}
}  // namespace

PlantRole::PlantRole(const config::ExperimentConfig& cfg)
    : model_(plants::make_axes_plant(cfg)), axes_(axis_plants(cfg)), input_(axes_.size()) {
  for (auto& a : axes_) a.reset(*model_);
}

PlantRole::PlantRole(const PlantRole& o) : model_(o.model_->clone()), axes_(o.axes_), input_(o.input_) {}

PlantRole& PlantRole::operator=(const PlantRole& o) {
  if (this != &o) *this = PlantRole(o);
  return *this;
}

void PlantRole::begin_trial(int /*trial*/) {
  for (auto& a : axes_) a.begin_trial(*model_);
}

void PlantRole::measure(double* y_m) {
  for (std::size_t a = 0; a < axes_.size(); ++a) y_m[a] = axes_[a].measure_m(*model_);
}

void PlantRole::apply(const double* u, double* applied) {
  for (std::size_t a = 0; a < axes_.size(); ++a) input_[a] = axes_[a].limit(u[a], applied[a]);
  model_->step(input_.data());
  for (auto& a : axes_) a.after_step(*model_);
}

LimitCounts PlantRole::limit_counts() const {
  LimitCounts c;
  for (const auto& a : axes_) {
    c.saturated += a.limit_counts().saturated;
    c.end_stop += a.limit_counts().end_stop;
  }
  return c;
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
      case config::TrajectoryType::kFile: {  // the file's samples; rates by central differences
        const auto& x = t.samples_m;
        const std::size_t last = x.size() - 1, i = std::min(k, last);
        const std::size_t a = i == 0 ? 0 : i - 1, b = i == last ? last : i + 1;
        const double h = cfg.sample_time_s;
        const double v = (x[b] - x[a]) / (static_cast<double>(b - a) * h);
        const double acc = i == 0 || i == last ? 0.0 : (x[i + 1] - 2.0 * x[i] + x[i - 1]) / (h * h);
        out[k] = {x[i], v, acc};
        break;
      }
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

bool update_fits(const LearningUpdate& u, Eigen::Index n, int axes) {
  const Eigen::Index all = n * axes;
  return (u.reference_offset_m.size() == 0 || u.reference_offset_m.size() == all) &&
         (u.feedforward_V.size() == 0 || u.feedforward_V.size() == all) &&
         (u.reference_m.size() == 0 || u.reference_m.size() == all) &&
         (u.pid_gains.size() == 0 || (u.pid_gains.size() == 3 * axes && (u.pid_gains.array() >= 0).all()));
}

namespace {
Eigen::VectorXd part(const Eigen::VectorXd& v, int a, Eigen::Index per_axis) {
  return v.size() == 0 ? Eigen::VectorXd() : Eigen::VectorXd(v.segment(a * per_axis, per_axis));
}
}  // namespace

TrialData axis_slice(const TrialData& d, int a) {
  const Eigen::Index n = d.samples_per_axis();
  TrialData s;
  s.trial = d.trial;
  s.applied_update_trial = d.applied_update_trial;
  s.held_actuations = d.held_actuations;
  s.limits = d.limits;
  s.wall_time_s = d.wall_time_s;
  s.reference_m = part(d.reference_m, a, n);
  s.reference_offset_m = part(d.reference_offset_m, a, n);
  s.rbf_offset_m = part(d.rbf_offset_m, a, n);
  s.position_m = part(d.position_m, a, n);
  s.feedback_V = part(d.feedback_V, a, n);
  s.feedforward_V = part(d.feedforward_V, a, n);
  s.control_V = part(d.control_V, a, n);
  s.applied_V = part(d.applied_V, a, n);
  if (d.estimates.rows() == d.samples()) s.estimates = d.estimates.middleRows(a * n, n);
  return s;
}

LearningUpdate axis_slice(const LearningUpdate& u, int a, int axes) {
  LearningUpdate s;
  s.apply_to_trial = u.apply_to_trial;
  s.based_on_trial = u.based_on_trial;
  const auto cut = [&](const Eigen::VectorXd& v, Eigen::Index per_axis) { return part(v, a, per_axis); };
  s.reference_offset_m = cut(u.reference_offset_m, u.reference_offset_m.size() / axes);
  s.feedforward_V = cut(u.feedforward_V, u.feedforward_V.size() / axes);
  s.reference_m = cut(u.reference_m, u.reference_m.size() / axes);
  s.pid_gains = cut(u.pid_gains, 3);
  return s;
}

LearningUpdate stacked(const std::vector<LearningUpdate>& per_axis, Eigen::Index n) {
  LearningUpdate out;
  if (per_axis.empty()) return out;
  out.apply_to_trial = per_axis.front().apply_to_trial;
  out.based_on_trial = per_axis.front().based_on_trial;
  const auto axes = static_cast<Eigen::Index>(per_axis.size());
  const auto join = [&](Eigen::VectorXd LearningUpdate::*field, Eigen::Index len) {
    bool any = false;
    for (const auto& u : per_axis) any = any || (u.*field).size() > 0;
    if (!any) return Eigen::VectorXd();
    Eigen::VectorXd v = Eigen::VectorXd::Zero(len * axes);
    for (Eigen::Index a = 0; a < axes; ++a) {
      const auto& x = per_axis[static_cast<std::size_t>(a)].*field;
      if (x.size() == len) v.segment(a * len, len) = x;
    }
    return v;
  };
  out.reference_offset_m = join(&LearningUpdate::reference_offset_m, n);
  out.feedforward_V = join(&LearningUpdate::feedforward_V, n);
  out.reference_m = join(&LearningUpdate::reference_m, n);
  out.pid_gains = join(&LearningUpdate::pid_gains, 3);
  if (out.reference_m.size() > 0) {
    // An axis that replaced no reference keeps its own x_d: the controller can't tell
    // zeros from a reference, so every axis must say (the tuner's third phase is of one axis).
    for (const auto& u : per_axis) {
      if (u.reference_m.size() != n) throw std::invalid_argument("stacked: a replaced reference must be every axis'");
    }
  }
  if (out.pid_gains.size() > 0) {
    for (const auto& u : per_axis) {
      if (u.pid_gains.size() != 3) throw std::invalid_argument("stacked: new gains must be every axis'");
    }
  }
  return out;
}

AxisController::AxisController(const config::ExperimentConfig& cfg, TrialData& record, Eigen::Index offset)
    : n_(cfg.samples_per_trial()), o_(offset), pid_(cfg.controller.gains, cfg.sample_time_s), record_(&record) {
  desired_ = desired_trajectory(cfg);
  model_feedforward_V_.setZero(n_);
  desired_position_m_.resize(n_);
  for (int k = 0; k < n_; ++k) {
    const auto& p = desired_[static_cast<std::size_t>(k)];
    desired_position_m_[k] = p.position_m;
    if (cfg.controller.feedforward == config::FeedforwardType::kInverseModel) {
      model_feedforward_V_[k] =
          learning::inverse_model_feedforward_V(cfg.controller.feedforward_model, p.velocity_m_s, p.acceleration_m_s2);
    }
  }
  record_->reference_m.segment(o_, n_) = desired_position_m_;
  if (cfg.controller.feedforward == config::FeedforwardType::kAdaptiveRipple) adaptive_.emplace(cfg.controller.adaptive);
  if (cfg.learning.has_rbf()) {
    learning::RbfParameters p;
    p.centres = cfg.learning.rbf.centres;
    p.period_s = cfg.period_s();
    p.spread_s = cfg.learning.rbf.spread_s;
    p.gain = cfg.learning.rbf.gain;
    rbf_.emplace(p, cfg.sample_time_s, n_);
  }
  learned_feedforward_V_.setZero(n_);
}

ControllerRole::ControllerRole(const config::ExperimentConfig& cfg) : n_(cfg.samples_per_trial()) {
  const Eigen::Index all = static_cast<Eigen::Index>(n_) * cfg.axes();
  record_.axes = cfg.axes();
  for (auto* v : {&record_.reference_m, &record_.reference_offset_m, &record_.rbf_offset_m, &record_.position_m,
                  &record_.feedback_V, &record_.feedforward_V, &record_.control_V, &record_.applied_V}) {
    v->setZero(all);
  }
  bool estimates = false;
  for (int a = 0; a < cfg.axes(); ++a) {
    estimates = estimates || cfg.axis(a).controller.feedforward == config::FeedforwardType::kAdaptiveRipple;
  }
  if (estimates) record_.estimates.setZero(all, 4);
  axes_.reserve(static_cast<std::size_t>(cfg.axes()));
  for (int a = 0; a < cfg.axes(); ++a) axes_.emplace_back(cfg.axis(a), record_, static_cast<Eigen::Index>(a) * n_);
}

void ControllerRole::begin_trial(int trial, const LearningUpdate& update) {
  if (!update_fits(update, n_, axes())) throw std::invalid_argument("ControllerRole: learning update has the wrong length");
  record_.trial = trial;
  record_.applied_update_trial = update.based_on_trial;
  record_.held_actuations = 0;
  record_.wall_time_s = 0.0;
  record_.applied_V.setZero();
  for (int a = 0; a < axes(); ++a) axes_[static_cast<std::size_t>(a)].begin_trial(update, a, axes());
}

void ControllerRole::step(int k, const double* y_m, const double* applied_previous, double* u) {
  for (std::size_t a = 0; a < axes_.size(); ++a) {
    if (k > 0) record_.applied_V[static_cast<Eigen::Index>(a) * n_ + k - 1] = applied_previous[a];
    u[a] = axes_[a].step(k, y_m[a]);
  }
}

int ControllerRole::feedforward_rejections() const {
  int r = 0;
  for (const auto& a : axes_) r += a.feedforward_rejections();
  return r;
}

void AxisController::begin_trial(const LearningUpdate& update, int axis, int axes) {
  // This axis' part of the stacked update, in place (no copy at the trial boundary).
  TrialData& r = *record_;
  const Eigen::Index all = static_cast<Eigen::Index>(n_) * axes, at = static_cast<Eigen::Index>(axis) * n_;
  if (update.pid_gains.size() == 3 * axes) {
    const auto g = update.pid_gains.segment(3 * axis, 3);
    pid_ = learning::PidController({g[0], g[1], g[2]}, pid_.sample_time_s());
  }
  if (update.reference_m.size() == all) {
    r.reference_m.segment(o_, n_) = update.reference_m.segment(at, n_);
  } else {
    r.reference_m.segment(o_, n_) = desired_position_m_;
  }
  if (update.reference_offset_m.size() == all) {
    r.reference_offset_m.segment(o_, n_) = update.reference_offset_m.segment(at, n_);
  } else {
    r.reference_offset_m.segment(o_, n_).setZero();
  }
  if (update.feedforward_V.size() == all) {
    learned_feedforward_V_ = update.feedforward_V.segment(at, n_);
  } else {
    learned_feedforward_V_.setZero();
  }
  r.rbf_offset_m.segment(o_, n_).setZero();
  r.position_m.segment(o_, n_).setZero();
  r.feedback_V.segment(o_, n_).setZero();
  r.feedforward_V.segment(o_, n_).setZero();
  r.control_V.segment(o_, n_).setZero();
  pid_.reset();
  if (adaptive_) adaptive_->restart_signals();
  previous_control_V_ = 0.0;  // the plant starts the trial at rest
}

void ControllerRole::take_record(TrialData& spare) {
  const auto same = [](const auto& a, const auto& b) { return a.rows() == b.rows() && a.cols() == b.cols(); };
  if (spare.axes != record_.axes || !same(spare.reference_m, record_.reference_m) ||
      !same(spare.reference_offset_m, record_.reference_offset_m) || !same(spare.rbf_offset_m, record_.rbf_offset_m) ||
      !same(spare.position_m, record_.position_m) || !same(spare.feedback_V, record_.feedback_V) ||
      !same(spare.feedforward_V, record_.feedforward_V) || !same(spare.control_V, record_.control_V) ||
      !same(spare.applied_V, record_.applied_V) || !same(spare.estimates, record_.estimates)) {
    throw std::invalid_argument("ControllerRole::take_record: the spare record has other sizes");
  }
  // Eigen moves its buffers: pointers change hands; the axes write into record_ by address,
  // which stays (its contents are swapped).
  std::swap(spare, record_);
}

Eigen::VectorXd AxisController::current_estimates() const {
  if (!adaptive_) return {};
  return adaptive_->applied_estimate();
}

double AxisController::step(int k, double position_m) {
  TrialData& r = *record_;
  const Eigen::Index i = o_ + k;
  if (rbf_) {
    // x_RBF(k) from the weights so far, then (3.6) with this sample's tracking error.
    r.rbf_offset_m[i] = rbf_->output_at_sample_m(k);
    // Only a non-finite error fails, and the nodes never pass a non-finite measurement.
    (void)rbf_->adapt_at_sample(k, r.reference_m[i] - position_m);
  }
  double feedforward_V = model_feedforward_V_[k] + learned_feedforward_V_[k];
  if (adaptive_) {
    // (2.18): u_ff from the estimates after this sample's RLS step (2.21)-(2.28).
    const auto out = adaptive_->update(position_m, previous_control_V_, desired_[static_cast<std::size_t>(k)]);
    if (out.status != learning::FeedforwardStatus::kOk) ++feedforward_rejections_;
    feedforward_V += out.total_V();
    r.estimates.row(i) = adaptive_->applied_estimate().transpose();
  }
  // thesis (3.7)/(3.9): the controller tracks x'_d = x_d + x_ILC + x_RBF
  const double reference = r.reference_m[i] + r.reference_offset_m[i] + r.rbf_offset_m[i];
  const double feedback_V = pid_.update(reference, position_m).voltage_V;
  const double u = feedback_V + feedforward_V;
  r.position_m[i] = position_m;
  r.feedback_V[i] = feedback_V;
  r.feedforward_V[i] = feedforward_V;
  r.control_V[i] = u;
  previous_control_V_ = u;
  return u;
}

}  // namespace iterum::roles
