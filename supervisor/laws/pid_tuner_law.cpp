// Chapter 4's auto-tuning as a learning law: phase 1 (trials 1..ilc_trials) is the
// configured law learning with PID1 (chapter 4's P-type ILC, or chapter 5's RC on the delay
// plant); after trial ilc_trials phase 2 fits PID2 by least squares (4.11)-(4.12) and
// combines the final PID (4.13); phase 3 prescribes the three validation trials (the final
// PID alone on x_d, then PID1 and the final PID on the step set-points) and measures them.
// With tuning.equivalent: both, phase 2 also fits the nonlinear equivalent and a fourth
// validation trial runs it alone on x_d: its PID as the gains, its terms as the feedforward
// (they depend on x_d and v_d only, so the controller's learned-feedforward input carries them).
#include "supervisor/laws/laws.hpp"
#include "supervisor/tuning.hpp"

namespace iterum::supervisor::laws {
namespace {

void put(std::vector<double>& s, const learning::PidTheta& g) {
  s.insert(s.end(), {g.kp_V_per_um, g.ki_V_per_um_s, g.kd_V_s_per_um});
}
learning::PidTheta get_theta(const std::vector<double>& s, std::size_t& at) {
  if (at + 3 > s.size()) throw std::invalid_argument("PID tuner: bad saved state");
  learning::PidTheta g;
  g.kp_V_per_um = s[at];
  g.ki_V_per_um_s = s[at + 1];
  g.kd_V_s_per_um = s[at + 2];
  at += 3;
  return g;
}
void put(std::vector<double>& s, const learning::PidFitResult& f) {
  s.insert(s.end(), {static_cast<double>(f.status), f.residual_rms_V, f.filtered_delta_u_rms_V, f.condition_number,
                     static_cast<double>(f.samples_used)});
  put(s, f.pid2);
}
void put(std::vector<double>& s, const learning::EquivalentFitResult& f) {  // the same head; coefficients apart
  learning::PidFitResult head;
  head.status = f.status;
  head.residual_rms_V = f.residual_rms_V;
  head.filtered_delta_u_rms_V = f.filtered_delta_u_rms_V;
  head.condition_number = f.condition_number;
  head.samples_used = f.samples_used;
  head.pid2 = f.pid2;
  put(s, head);
}
template <class Fit>
void get_fit(const std::vector<double>& s, std::size_t& at, Fit& f) {
  if (at + 5 > s.size()) throw std::invalid_argument("PID tuner: bad saved state");
  f.status = static_cast<learning::PidFitStatus>(static_cast<int>(s[at]));
  f.residual_rms_V = s[at + 1];
  f.filtered_delta_u_rms_V = s[at + 2];
  f.condition_number = s[at + 3];
  f.samples_used = static_cast<Eigen::Index>(s[at + 4]);
  at += 5;
  f.pid2 = get_theta(s, at);
}
void put(std::vector<double>& s, const std::vector<learning::StepResponseMetrics>& steps) {
  s.push_back(static_cast<double>(steps.size()));
  for (const auto& m : steps) {
    s.insert(s.end(), {static_cast<double>(m.status), m.rose ? 1.0 : 0.0, m.settled ? 1.0 : 0.0, m.rise_time_s,
                       m.settling_time_s, m.overshoot_percent, m.e_max, m.e_rms});
  }
}
std::vector<learning::StepResponseMetrics> get_steps(const std::vector<double>& s, std::size_t& at) {
  if (at >= s.size()) throw std::invalid_argument("PID tuner: bad saved state");
  const auto count = static_cast<std::size_t>(s[at++]);
  if (at + 8 * count > s.size()) throw std::invalid_argument("PID tuner: bad saved state");
  std::vector<learning::StepResponseMetrics> steps(count);
  for (auto& m : steps) {
    m.status = static_cast<learning::StepMetricsStatus>(static_cast<int>(s[at]));
    m.rose = s[at + 1] != 0.0;
    m.settled = s[at + 2] != 0.0;
    m.rise_time_s = s[at + 3];
    m.settling_time_s = s[at + 4];
    m.overshoot_percent = s[at + 5];
    m.e_max = s[at + 6];
    m.e_rms = s[at + 7];
    at += 8;
  }
  return steps;
}

class PidTunerLaw final : public LearningLaw {
 public:
  PidTunerLaw(const config::ExperimentConfig& cfg, std::unique_ptr<LearningLaw> inner)
      : cfg_(cfg), inner_(std::move(inner)) {}

  roles::LearningUpdate initial_update() const override {
    return inner_ ? inner_->initial_update() : roles::LearningUpdate{};
  }

  Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) override {
    const int ilc = cfg_.tuning.ilc_trials;
    if (in.data.trial < ilc) return inner_ ? inner_->update(in, next, why) : Outcome::kLearned;
    // Phase 3 (no ILC): the tuned PID alone on x_d, then PID1 and the tuned PID on steps.
    if (!tuning_) {
      if (why) *why = "no PID fit to validate";
      return Outcome::kRejected;
    }
    const int step = in.data.trial - ilc;  // 0, 1, 2 (3: the nonlinear equivalent)
    if (step == 3 && tuning_->nonlinear) {
      const auto& nl = *tuning_->nonlinear;
      const learning::PidTheta g = nl.usable() ? nl.final_pid.gains : tuning_->pid1;
      next.pid_gains = Eigen::Vector3d(g.kp_V_per_um, g.ki_V_per_um_s, g.kd_V_s_per_um);
      if (nl.usable()) next.feedforward_V = nonlinear_feedforward_V(cfg_, nl);
      return Outcome::kValidation;
    }
    const learning::PidTheta g = step == 1 ? tuning_->pid1 : tuning_->validated();
    next.pid_gains = Eigen::Vector3d(g.kp_V_per_um, g.ki_V_per_um_s, g.kd_V_s_per_um);
    if (step >= 1) next.reference_m = step_sequence_m(cfg_.tuning, cfg_.sample_time_s, in.data.samples());
    return Outcome::kValidation;
  }

  // Trials after ilc_trials run the fit's gains or PID1 on prescribed references.
  bool judged_by_guard(int trial) const override { return trial <= cfg_.tuning.ilc_trials; }

  std::string recorded(const TrialInput& in, const std::vector<TrialSummary>& trials,
                       const std::string& results_dir) override {
    // Phase 2 after the ILC trials; phase 3's figures from the validation trials.
    const roles::TrialData& d = in.data;
    const int ilc = cfg_.tuning.ilc_trials;
    if (d.trial == ilc) {
      tuning_ = tune_pid(cfg_, d, in.applied_feedforward);
      return write_tuning(results_dir, *tuning_);
    }
    // The learner's own last trial, what its equivalents are measured against (not state:
    // the trials' figures are the run's record).
    for (const auto& s : trials) {
      if (s.trial == ilc) phase3_.learner_e_rms_um = s.metrics.e_rms;
    }
    if (d.trial == ilc + 1) {
      phase3_.pid1_e_rms_um = trials.front().metrics.e_rms;
      phase3_.tuned_e_rms_um = trials.back().metrics.e_rms;
    } else if (d.trial == ilc + 2) {
      phase3_.pid1_steps = step_metrics(cfg_.tuning, cfg_.sample_time_s, d);
    } else if (d.trial == ilc + 3 && tuning_) {
      phase3_.tuned_steps = step_metrics(cfg_.tuning, cfg_.sample_time_s, d);
      return write_tuning(results_dir, *tuning_, &phase3_);
    } else if (d.trial == ilc + 4 && tuning_ && tuning_->nonlinear) {
      phase3_.nonlinear_e_rms_um = trials.back().metrics.e_rms;
      return write_tuning(results_dir, *tuning_, &phase3_);
    }
    return "";
  }

  // [inner law's state length, its state..., has fit, fit..., phase 3's figures].
  std::vector<double> save_state() const override {
    std::vector<double> s;
    const std::vector<double> inner = inner_ ? inner_->save_state() : std::vector<double>{};
    s.push_back(static_cast<double>(inner.size()));
    s.insert(s.end(), inner.begin(), inner.end());
    s.push_back(tuning_ ? 1.0 : 0.0);
    if (tuning_) {
      put(s, tuning_->pid1);
      put(s, tuning_->fit);
      s.push_back(static_cast<double>(tuning_->final_pid.status));
      put(s, tuning_->final_pid.gains);
      // The fits beyond the thesis' follow only when the config asks for them (the shape
      // is the config's, as restore_state reads it).
      if (tuning_->nonlinear) {
        const auto& nl = *tuning_->nonlinear;
        put(s, nl.fit);
        laws::append(s, nl.fit.coefficients_V);
        s.push_back(static_cast<double>(nl.final_pid.status));
        put(s, nl.final_pid.gains);
      }
      if (tuning_->delay_compensated_fit) put(s, *tuning_->delay_compensated_fit);
    }
    s.insert(s.end(), {phase3_.pid1_e_rms_um, phase3_.tuned_e_rms_um});
    put(s, phase3_.pid1_steps);
    put(s, phase3_.tuned_steps);
    if (cfg_.tuning.nonlinear_equivalent) s.push_back(phase3_.nonlinear_e_rms_um);
    return s;
  }
  void restore_state(const std::vector<double>& s) override {
    std::size_t at = 0;
    auto next = [&] {
      if (at >= s.size()) throw std::invalid_argument("PID tuner: bad saved state");
      return s[at++];
    };
    const auto inner_size = static_cast<std::size_t>(next());
    if (at + inner_size > s.size()) throw std::invalid_argument("PID tuner: bad saved state");
    const std::vector<double> inner(s.begin() + static_cast<std::ptrdiff_t>(at),
                                    s.begin() + static_cast<std::ptrdiff_t>(at + inner_size));
    at += inner_size;
    std::optional<PidTuning> tuning;
    if (next() != 0.0) {
      PidTuning t;
      t.pid1 = get_theta(s, at);
      get_fit(s, at, t.fit);
      t.final_pid.status = static_cast<learning::FinalPidStatus>(static_cast<int>(next()));
      t.final_pid.gains = get_theta(s, at);
      if (cfg_.tuning.nonlinear_equivalent) {
        NonlinearTuning nl;
        nl.terms.ripple_harmonics = cfg_.tuning.ripple_harmonics;
        nl.terms.ripple_period_m = cfg_.tuning.ripple_period_m;
        get_fit(s, at, nl.fit);
        nl.fit.coefficients_V = laws::take(s, at);
        nl.final_pid.status = static_cast<learning::FinalPidStatus>(static_cast<int>(next()));
        nl.final_pid.gains = get_theta(s, at);
        t.nonlinear = nl;
      }
      if (const int delay = compensated_delay_samples(cfg_); delay > 0) {
        learning::PidFitResult f;
        get_fit(s, at, f);
        t.delay_compensated_fit = f;
        t.delay_samples = delay;
      }
      tuning = t;
    }
    Phase3 p;
    p.pid1_e_rms_um = next();
    p.tuned_e_rms_um = next();
    p.pid1_steps = get_steps(s, at);
    p.tuned_steps = get_steps(s, at);
    if (cfg_.tuning.nonlinear_equivalent) p.nonlinear_e_rms_um = next();
    if (at != s.size()) throw std::invalid_argument("PID tuner: bad saved state");
    if (inner_) {
      inner_->restore_state(inner);
    } else if (!inner.empty()) {
      throw std::invalid_argument("PID tuner: bad saved state");
    }
    tuning_ = tuning;
    phase3_ = std::move(p);
  }

 private:
  const config::ExperimentConfig& cfg_;
  std::unique_ptr<LearningLaw> inner_;  // phase 1's law (nullptr: PID1 alone)
  std::optional<PidTuning> tuning_;     // phase 2's fit
  Phase3 phase3_;
};

}  // namespace

std::unique_ptr<LearningLaw> make_pid_tuner(const config::ExperimentConfig& cfg, std::unique_ptr<LearningLaw> inner) {
  return std::make_unique<PidTunerLaw>(cfg, std::move(inner));
}

}  // namespace iterum::supervisor::laws
