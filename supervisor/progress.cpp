#include "supervisor/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace iterum::supervisor {
namespace {
std::string clock_text(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long t = std::lround(s);
  char b[32];
  if (t >= 3600) {
    std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  } else {
    std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
  }
  return b;
}
std::string pretty(const std::string& u) { return u == "um" ? "µm" : u == "1" ? "" : u; }
}  // namespace

ProgressLine::ProgressLine(std::FILE* out, std::string name, int trials, int interactive)
    : out_(out), name_(std::move(name)), trials_(std::max(1, trials)), t0_(std::chrono::steady_clock::now()) {
  interactive_ = interactive < 0 ? (out_ && ::isatty(::fileno(out_))) : interactive != 0;
}

void ProgressLine::running(int trial, double fraction) {
  trial_ = std::clamp(trial, 1, trials_);
  fraction_ = std::clamp(fraction, 0.0, 1.0);
  draw(false);
}

void ProgressLine::trial_done(int trial, double e_max, double e_rms, const std::string& unit, long long held) {
  done_ = std::max(done_, trial);
  trial_ = std::min(trial + 1, trials_);
  fraction_ = trial >= trials_ ? 1.0 : 0.0;
  e_max_ = e_max;
  e_rms_ = e_rms;
  unit_ = unit;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  char b[256];
  std::snprintf(b, sizeof b, "trial %d/%d  e_max = %.6g %s  e_rms = %.6g %s  elapsed %s", trial, trials_, e_max,
                pretty(unit).c_str(), e_rms, pretty(unit).c_str(), clock_text(el).c_str());
  std::string line = b;
  if (held >= 0) line += "  held " + std::to_string(held);
  // On a terminal too, one line per finished trial stays above the live line: the history.
  note(line);
  if (interactive_ && !drawn_) draw(true);
}

void ProgressLine::note(const std::string& line) {
  if (!out_) return;
  if (interactive_ && drawn_) {
    std::fprintf(out_, "\r%-*s\r", static_cast<int>(last_width_), "");  // wipe the progress line
  }
  std::fprintf(out_, "%s\n", line.c_str());
  if (interactive_ && drawn_) draw(true);
  std::fflush(out_);
}

void ProgressLine::finish(const std::string& outcome) {
  if (interactive_ && drawn_) {
    draw(true);
    std::fputc('\n', out_);
  }
  if (out_ && !outcome.empty()) std::fprintf(out_, "%s\n", outcome.c_str());
  if (out_) std::fflush(out_);
}

void ProgressLine::draw(bool force) {
  if (!interactive_ || !out_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  const double el = std::chrono::duration<double>(now - t0_).count();
  const double progress = (done_ >= trials_ ? trials_ : (trial_ - 1) + fraction_) / trials_;
  const double eta = progress > 1e-3 ? el / progress * (1.0 - progress) : NAN;
  char b[256];
  std::string errs = "e_max -  e_rms -";
  if (e_max_ >= 0) {
    char e[128];
    std::snprintf(e, sizeof e, "e_max %.4g %s  e_rms %.4g %s", e_max_, pretty(unit_).c_str(), e_rms_,
                  pretty(unit_).c_str());
    errs = e;
  }
  std::snprintf(b, sizeof b, "%s  trial %d/%d %3.0f%%  %s  elapsed %s  ETA %s", name_.c_str(), trial_, trials_,
                100.0 * (done_ >= trials_ ? 1.0 : fraction_), errs.c_str(), clock_text(el).c_str(),
                clock_text(eta).c_str());
  std::string line = b;
  const std::size_t width = line.size();
  if (width < last_width_) line.append(last_width_ - width, ' ');  // wipe a longer previous line
  last_width_ = width;
  std::fprintf(out_, "\r%s", line.c_str());
  std::fflush(out_);
  drawn_ = true;
}

}  // namespace iterum::supervisor
