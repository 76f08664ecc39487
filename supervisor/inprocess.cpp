#include "supervisor/inprocess.hpp"

#include <algorithm>
#include <chrono>
#include <vector>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "core/log.hpp"

namespace iterum::supervisor {
namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// In process, the experiment's reports go to its log and to the progress line: each
// trial's figures, and each guard event as a line of its own on the terminal.
class InprocessObserver final : public LogObserver {
 public:
  InprocessObserver(const config::ExperimentConfig& cfg, ProgressLine* progress)
      : LogObserver(cfg), cfg_(cfg), progress_(progress) {}
  void trial_recorded(const TrialSummary& s) override {
    LogObserver::trial_recorded(s);
    if (progress_) progress_->trial_done(s.trial, s.metrics.e_max, s.metrics.e_rms, cfg_.output.unit);
  }
  void guard_event(const GuardEvent& e, const std::string& text) override {
    LogObserver::guard_event(e, text);
    if (progress_) progress_->note(text);
  }
  void result(const std::string& text) override {
    LogObserver::result(text);
    if (progress_) progress_->note(text);  // the PID tuner's gains: a person running it wants them
  }

 private:
  const config::ExperimentConfig& cfg_;
  ProgressLine* progress_;
};
}  // namespace

int run_trials(const config::ExperimentConfig& cfg, Experiment& exp, const std::atomic<bool>* stop,
               roles::TrialData* last, ProgressLine* progress) {
  roles::PlantRole plant(cfg);
  roles::ControllerRole ctl(cfg);
  const int n = ctl.samples_per_trial();
  const auto axes = static_cast<std::size_t>(cfg.axes());
  // Per axis: the sensor's reading, the command, and what the plant applied (the nodes'
  // Measurement and Actuation, without the wire).
  std::vector<double> y(axes), u(axes), applied(axes);
  roles::LearningUpdate update = exp.initial_update();
  std::string last_why;  // a reason is reported once, not every trial
  for (int trial = 1; trial <= cfg.trials; ++trial) {
    if (stop && stop->load()) return trial - 1;
    const auto t0 = Clock::now();
    plant.begin_trial(trial);
    ctl.begin_trial(trial, update);
    std::fill(applied.begin(), applied.end(), 0.0);
    for (int k = 0; k < n; ++k) {
      plant.measure(y.data());
      ctl.step(k, y.data(), applied.data(), u.data());
      if (k + 1 < n) plant.apply(u.data(), applied.data());
      if (progress && (k & 1023) == 0) progress->running(trial, static_cast<double>(k) / n);
    }
    auto& d = ctl.record();
    d.wall_time_s = seconds_since(t0);
    d.limits = plant.limit_counts();
    exp.record(d);  // reported to the experiment's observer (the progress line in process)
    if (trial < cfg.trials) {
      std::string why;
      if (auto next = exp.learn(d, trial + 1, &why)) {
        update = std::move(*next);
      } else {
        if (why != last_why) {
          log::warn("trial {} not learned from ({}); the last good update stays", trial, why);
        }
        last_why = why;
        update = exp.last_good_update(trial + 1);
      }
    }
  }
  if (last) *last = ctl.record();
  return cfg.trials;
}

int run_inprocess(const config::ExperimentConfig& cfg, const std::string& out_dir, const std::atomic<bool>& stop,
                  bool verbose) {
  const auto t_start = Clock::now();
  try {
    if (!verbose) {  // the log in its file, the terminal shows the progress line and warnings
      std::filesystem::create_directories(out_dir + "/logs");
      log::also_to_file(out_dir + "/logs/inprocess.log");
    }
    std::optional<ProgressLine> progress;
    if (!verbose) progress.emplace(stdout, cfg.name, cfg.trials);
    InprocessObserver observer(cfg, progress ? &*progress : nullptr);
    Experiment exp(cfg, out_dir, &observer);
    const int done = run_trials(cfg, exp, &stop, nullptr, progress ? &*progress : nullptr);
    if (progress) progress->finish("");
    if (done < cfg.trials) {
      exp.finish("inprocess", seconds_since(t_start), "interrupted");
      log::warn("interrupted after {} trials", done);
      return 130;
    }
    exp.finish("inprocess", seconds_since(t_start), "complete");
    return 0;
  } catch (const std::exception& e) {
    log::error("{}", e.what());
    return 1;
  }
}

}  // namespace iterum::supervisor
