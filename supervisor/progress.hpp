// The run's progress for a person: on a terminal one line redrawn in place (trial i/N,
// percent of the current trial, latest e_max/e_rms, elapsed, ETA); otherwise one plain
// line per finished trial.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace iterum::supervisor {

class ProgressLine {
 public:
  // interactive: redraw in place (default: whether `out` is a terminal).
  ProgressLine(std::FILE* out, std::string name, int trials, int interactive = -1);
  // The trial in progress is `trial` (1-based), `fraction` of it done.
  void running(int trial, double fraction);
  // A trial finished with these figures (unit as in the config, e.g. "um"); held >= 0: the
  // actuations the plant held in it (real time), shown with them.
  void trial_done(int trial, double e_max, double e_rms, const std::string& unit, long long held = -1);
  // A line of its own (e.g. a safety event), above the progress line on a terminal.
  void note(const std::string& line);
  // Ends the line on a terminal; `outcome` (e.g. "done", "failed") is printed after it.
  void finish(const std::string& outcome);
  bool interactive() const { return interactive_; }

 private:
  void draw(bool force);
  std::FILE* out_;
  std::string name_, unit_;
  int trials_ = 0, trial_ = 1, done_ = 0;
  double fraction_ = 0.0, e_max_ = -1.0, e_rms_ = -1.0;
  bool interactive_ = false, drawn_ = false;
  std::size_t last_width_ = 0;
  std::chrono::steady_clock::time_point t0_, last_draw_{};
};

}  // namespace iterum::supervisor
