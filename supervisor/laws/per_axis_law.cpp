// Several axes, each learning on its own (independent per-axis ILC): one law per axis,
// built from that axis' config, each given its axis' slice of the trial record and of the
// feedforward applied, their updates stacked back into one (the axes one after another,
// as the IDL's LearningUpdate). A single-axis law never sees another axis; a law that
// couples the axes (cross-coupled ILC) implements LearningLaw on the stacked record itself.
#include <stdexcept>

#include "supervisor/laws/laws.hpp"

namespace iterum::supervisor::laws {
namespace {

class PerAxisLaw final : public LearningLaw {
 public:
  PerAxisLaw(const config::ExperimentConfig& cfg, std::vector<std::unique_ptr<LearningLaw>> laws)
      : n_(cfg.samples_per_trial()), laws_(std::move(laws)) {
    for (int a = 0; a < cfg.axes(); ++a) names_.push_back(cfg.axis(a).axis_name);
  }

  roles::LearningUpdate initial_update() const override {
    std::vector<roles::LearningUpdate> parts;
    for (const auto& l : laws_) parts.push_back(l->initial_update());
    return roles::stacked(parts, n_);
  }

  Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) override {
    std::vector<roles::LearningUpdate> parts(laws_.size());
    Outcome outcome = Outcome::kLearned;
    const int axes = static_cast<int>(laws_.size());
    for (int a = 0; a < axes; ++a) {
      const roles::TrialData d = roles::axis_slice(in.data, a);
      const Eigen::VectorXd applied = axis_feedforward(in, a);
      auto& part = parts[static_cast<std::size_t>(a)];
      part.apply_to_trial = next.apply_to_trial;
      part.based_on_trial = next.based_on_trial;
      std::string axis_why;
      const Outcome o = laws_[static_cast<std::size_t>(a)]->update({d, applied}, part, &axis_why);
      if (o == Outcome::kRejected) {
        if (why) *why = "axis " + names_[static_cast<std::size_t>(a)] + ": " + axis_why;
        return Outcome::kRejected;  // one axis' update alone would desynchronise the axes
      }
      if (a > 0 && o != outcome) throw std::logic_error("PerAxisLaw: the axes' laws disagree on the trial's kind");
      outcome = o;
    }
    const int apply_to = next.apply_to_trial, based_on = next.based_on_trial;
    next = roles::stacked(parts, n_);
    next.apply_to_trial = apply_to;
    next.based_on_trial = based_on;
    return outcome;
  }

  bool judged_by_guard(int trial) const override { return laws_.front()->judged_by_guard(trial); }

  std::string recorded(const TrialInput& in, const std::vector<TrialSummary>& trials,
                       const std::string& results_dir) override {
    std::string lines;
    for (std::size_t a = 0; a < laws_.size(); ++a) {
      const int ax = static_cast<int>(a);
      const roles::TrialData d = roles::axis_slice(in.data, ax);
      const Eigen::VectorXd applied = axis_feedforward(in, ax);
      const std::string l = laws_[a]->recorded({d, applied}, trials, results_dir);
      if (!l.empty()) lines += (lines.empty() ? "" : "\n") + ("axis " + names_[a] + ": ") + l;
    }
    return lines;
  }

  // Each axis' state with its length before it.
  std::vector<double> save_state() const override {
    std::vector<double> out;
    for (const auto& l : laws_) {
      const std::vector<double> s = l->save_state();
      append(out, Eigen::Map<const Eigen::VectorXd>(s.data(), static_cast<Eigen::Index>(s.size())));
    }
    return out;
  }
  void restore_state(const std::vector<double>& state) override {
    std::size_t at = 0;
    std::vector<std::vector<double>> parts;
    for (std::size_t a = 0; a < laws_.size(); ++a) {
      const Eigen::VectorXd v = take(state, at);
      parts.emplace_back(v.data(), v.data() + v.size());
    }
    if (at != state.size()) throw std::invalid_argument("learning law: saved state of another shape");
    for (std::size_t a = 0; a < laws_.size(); ++a) laws_[a]->restore_state(parts[a]);
  }

 private:
  // Axis a's part of the learned feedforward applied in the trial (zeros when none).
  Eigen::VectorXd axis_feedforward(const TrialInput& in, int a) const {
    return in.applied_feedforward.size() == in.data.samples() ? Eigen::VectorXd(in.applied_feedforward.segment(a * n_, n_))
                                                             : Eigen::VectorXd::Zero(n_);
  }
  Eigen::Index n_;
  std::vector<std::unique_ptr<LearningLaw>> laws_;
  std::vector<std::string> names_;
};

}  // namespace

std::unique_ptr<LearningLaw> make_per_axis(const config::ExperimentConfig& cfg,
                                           std::unique_ptr<LearningLaw> (*make_one)(const config::ExperimentConfig&)) {
  std::vector<std::unique_ptr<LearningLaw>> laws;
  for (int a = 0; a < cfg.axes(); ++a) laws.push_back(make_one(cfg.axis(a)));
  return std::make_unique<PerAxisLaw>(cfg, std::move(laws));
}

}  // namespace iterum::supervisor::laws
