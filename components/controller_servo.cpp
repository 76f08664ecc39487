#include "components/controller_servo.hpp"

#include "components/sample_checks.hpp"

namespace iterum::nodes {
using dds::TopicKind;

ControllerServo::ControllerServo(dds::Participant& part, const config::ExperimentConfig& cfg, std::uint64_t run,
                                 roles::ControllerRole& ctl, dds::Reader<msg::Measurement>& meas_r,
                                 dds::Writer<msg::Actuation>& act_w, int answered, WriterCensus& census)
    : cfg_(cfg),
      run_(run),
      ctl_(ctl),
      meas_r_(meas_r),
      census_(census),
      act_w_(act_w),
      n_(ctl.samples_per_trial()),
      axes_(static_cast<std::size_t>(ctl.axes())),
      publish_every_(cfg.controller.publish_estimates_every),
      answered_(answered),
      // As deep as the servo reader's history (qos.cpp): the next trial's first steps
      // arrive before it is armed (real time), or one node's steps before another's.
      parts_(axes_, cfg.dds.plant_nodes == config::PlantNodes::kPerAxis, n_, 4096, answered + 1),
      y_(axes_, 0.0),
      applied_(axes_, 0.0) {
  a_.input().resize(axes_);  // sized once: the servo path assigns in place
  for (std::size_t p = 0; p < parts_.parts(); ++p) {
    part_roles_.push_back(parts_.parts() == 1 ? "the plant"
                                              : components::plant_axis_role(cfg.axis(static_cast<int>(p)).axis_name));
  }
  // Online estimates go out as they evolve, decimated, for any DDS tool to watch.
  est_w_ = part.writer<msg::ParameterEstimatesPubSubType>(dds::kParameterEstimatesTopic, TopicKind::kLatched);
  est_.run_id(run);
  for (const auto& name : roles::estimate_names(cfg)) est_.names().push_back(name);
  est_.values().resize(est_.names().size());
  a_.run_id(run);
  listening_ = part.listen(meas_r_, [this] { on_measurement(); });
}

void ControllerServo::arm(int trial) {
  std::lock_guard<std::mutex> lock(m_);
  trial_ = trial;
  next_step_ = 0;
  watch_.arm();
  answer_complete();
}

void ControllerServo::fail(const std::string& why) {
  std::lock_guard<std::mutex> lock(m_);
  if (failure_.empty()) failure_ = why;
  trial_ = 0;
  watch_.finish();
}

std::uint64_t ControllerServo::dropped() {
  std::lock_guard<std::mutex> lock(m_);
  return dropped_;
}

std::string ControllerServo::missing_part(int trial, int step) {
  std::lock_guard<std::mutex> lock(m_);
  const std::size_t p = parts_.missing(trial, step);
  return p < part_roles_.size() ? part_roles_[p] : part_roles_.front();
}

void ControllerServo::answer_complete() {
  while (trial_ != 0 && parts_.complete(trial_, next_step_)) answer(parts_.take(y_.data(), applied_.data()));
}

// With m_ held; s is the awaited step, in y_, applied_.
void ControllerServo::answer(const components::AssembledStep& s) {
  const int k = next_step_;
  held_ = s.held;
  limits_ = {static_cast<int>(s.saturated), static_cast<int>(s.end_stop)};
  if (parts_.parts() > 1) skew_.record(1e-3 * static_cast<double>(s.skew_ns));
  a_.trial(static_cast<uint32_t>(trial_));
  a_.step(static_cast<uint32_t>(k));
  ctl_.step(k, y_.data(), applied_.data(), a_.input().data());
  if (!act_w_.write_within(a_, cfg_.dds.stall_timeout_s)) {
    failure_ = "cannot publish an actuation: the plant acknowledged nothing for " +
               std::to_string(cfg_.dds.stall_timeout_s) + " s";
  } else if (ctl_.has_estimates() && (k % publish_every_ == 0 || k + 1 == n_)) {
    const auto& row = ctl_.record().estimates.row(k);
    for (Eigen::Index j = 0; j < row.size(); ++j) est_.values()[static_cast<std::size_t>(j)] = row[j];
    est_.trial(static_cast<uint32_t>(trial_));
    est_.step(static_cast<uint32_t>(k));
    est_w_.write(est_);
  }
  next_step_ = k + 1;
  watch_.step.store(next_step_, std::memory_order_relaxed);
  if (next_step_ == n_ || !failure_.empty()) {
    answered_ = trial_;
    trial_ = 0;
    watch_.finish();
  }
}

std::size_t ControllerServo::part_of(const msg::Measurement& s) const {
  if (s.run_id() != run_ || s.output().size() != s.applied_input().size() || !checks::all_finite(s.output()) ||
      !checks::all_finite(s.applied_input())) {
    return parts_.parts();
  }
  return parts_.part_of(s.first_axis(), s.output().size());
}

void ControllerServo::on_measurement() {
  std::lock_guard<std::mutex> lock(m_);
  std::int64_t received_ns = 0;
  dds::PeerId sender{};
  while (meas_r_.take(sample_, &received_ns, &sender)) {
    const auto& s = sample_;
    if (!census_.admit(sender, trial_ != 0 ? trial_ : answered_ + 1)) {
      ++dropped_;  // another participant's: never answered
      continue;
    }
    // Queued in order per node: the armed trial's next steps, or (real time) the next
    // trial's first ones before it is armed.
    const bool queued = (trial_ != 0 || failure_.empty()) &&
                        parts_.offer(part_of(s), static_cast<int>(s.trial()), static_cast<int>(s.step()),
                                     s.output().data(), s.applied_input().data(), s.held_actuations(), s.saturated(),
                                     s.end_stop(), received_ns) == components::StepAssembly::Offer::kQueued;
    if (!queued) ++dropped_;
  }
  answer_complete();
}

}  // namespace iterum::nodes
