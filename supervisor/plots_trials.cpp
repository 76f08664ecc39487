// The report's trial-level figures (plots_style.hpp): e_max and e_rms per trial (a tuner's
// learning and validation trials apart), the synchronisation error of two axes per trial,
// and the law's convergence condition against frequency.
#include <algorithm>
#include <cmath>

#include "core/text.hpp"
#include "supervisor/plots_style.hpp"
#include "supervisor/results.hpp"

namespace iterum::supervisor::plots_detail {
namespace {
using text::format;

// A law with probe rollouts (trials.csv's rollout column): the probes measure, they do not
// learn; the plot shows the other trials only, from a data block written into the script.
std::vector<TrialRow> plotted_trials(const RunData& run) {
  if (!run.has_rollouts) return run.trials;
  std::vector<TrialRow> rows;
  for (const auto& r : run.trials) {
    if (!text::starts_with(r.rollout, "probe")) rows.push_back(r);
  }
  return rows;
}

// The commands of one convergence panel: e_max and e_rms of the trials numbered from..to
// of `data` (trials.csv, or the data block of a law's learning trials; rows outside are not
// drawn); `scale` says why the error axis is linear.
std::string convergence_panel(const std::vector<TrialRow>& all, int from, int to, const std::string& title,
                              const Labels& l, const std::string& data, std::string& scale) {
  // Log scale when the errors span a decade or more (and all are positive and finite).
  bool positive = true;
  double lo = HUGE_VAL, hi = 0;
  int n = 0;
  for (const auto& r : all) {
    if (r.trial < from || r.trial > to) continue;
    ++n;
    positive = positive && r.e_max > 0 && r.e_rms > 0 && std::isfinite(r.e_max) && std::isfinite(r.e_rms);
    lo = std::min({lo, r.e_max, r.e_rms});
    hi = std::max({hi, r.e_max, r.e_rms});
  }
  const bool log_y = positive && hi >= 10 * lo;
  const bool whole = from <= all.front().trial && to >= all.back().trial;
  std::string b = "  set title " + gp(title) + "\n";
  b += "  set xlabel 'trial'\n  set ylabel " + gp(with_unit("tracking error", l.axis_u)) + "\n";
  b += "  set xrange [" + std::to_string(from - 0.5) + ":" + std::to_string(to + 0.5) + "]\n";
  if (n <= 30) b += "  set xtics 1\n";
  b += "  set format x '%.0f'\n";
  b += log_y ? "  set logscale y\n  set mytics 10\n  set grid mytics\n  set format y '%g'\n"
             : "  unset logscale y\n  set yrange [0:*]\n";
  b += "  set key top right\n";
  const std::string with = n <= 100 ? "linespoints" : "lines";
  // Rows outside the panel's trials are NaN: not drawn, not joined.
  const std::string pick = "($1 >= " + std::to_string(from) + " && $1 <= " + std::to_string(to) + " ? $";
  const std::string y2 = whole ? "2" : pick + "2 : NaN)", y3 = whole ? "3" : pick + "3 : NaN)";
  b += "  plot " + data + " using 1:" + y2 + " with " + with + " ls 1 title 'e_max (maximum |e|)', \\\n" +
       "       " + data + " using 1:" + y3 + " with " + with + " ls 2 title 'e_rms (RMS of e)'\n";
  if (!log_y) scale = positive ? "the errors span less than a decade" : "an error is zero or not finite";
  return b;
}

}  // namespace

// e_max and e_rms per trial; a tune_pid run's learning trials (1..tuning.ilc_trials) and its
// validation trials (other references: the step sequence's errors are the steps) apart; a
// law's probe rollouts left out (they measure, they do not learn).
void add_convergence(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  const std::vector<TrialRow> trials = plotted_trials(run);
  if (trials.empty()) return;
  const int first = trials.front().trial, last = trials.back().trial;
  const int learned_to = learning_trials_end(run, l);
  Figure f{"convergence", "Convergence: e_max and e_rms per trial", "", 900, 500, "", ""};
  std::string data = "'trials.csv' skip 1";
  std::string what = "tracking error per trial";
  if (run.has_rollouts) {
    f.caption = "Convergence: e_max and e_rms per learning trial (the probe rollouts left out)";
    f.data = "$learning << EOD\n";
    for (const auto& r : trials) {
      f.data += std::to_string(r.trial) + "," + format("%.17g", r.e_max) + "," + format("%.17g", r.e_rms) + "\n";
    }
    f.data += "EOD\n";
    data = "$learning";
    what = "tracking error per learning trial (probes left out)";
  }
  std::string scale;
  if (learned_to >= first && learned_to < last) {
    f.caption += ": the learning trials and the validation trials apart";
    f.height = 760;
    std::string vscale;
    f.body += "  set multiplot layout 2,1 title " + gp(l.title_head + what) + "\n";
    f.body += convergence_panel(trials, first, learned_to,
                                "learning trials " + std::to_string(first) + "-" + std::to_string(learned_to), l, data,
                                scale);
    f.body += convergence_panel(trials, learned_to + 1, last,
                                "validation trials " + std::to_string(learned_to + 1) + "-" + std::to_string(last) +
                                    " (other references)", l, data, vscale);
    f.body += "  unset multiplot\n";
    f.note = "Trials " + std::to_string(learned_to + 1) + "-" + std::to_string(last) +
             " validate the tuned PID: first on the reference, then PID1 and the tuned PID on the step "
             "set-points (their errors are the steps themselves; Figure 4.10's plot shows them).";
    if (!scale.empty()) f.note += " Linear error scale of the learning trials: " + scale + ".";
    if (!vscale.empty()) f.note += " Linear error scale of the validation trials: " + vscale + ".";
  } else {
    f.body = convergence_panel(trials, first, last, l.title_head + what, l, data, scale);
    if (!scale.empty()) f.note = "Linear error scale: " + scale + ".";
  }
  figs.push_back(f);
}

// Two synchronised axes (trials.csv's e_max_sync/e_rms_sync after each axis' figures): each
// axis' e_rms and the synchronisation error e1 - e2's e_max and e_rms per trial, on one log
// scale, so the skew's learning stands beside the axes'.
void add_synchronisation(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  if (!run.has_file("trials.csv")) return;
  const CsvShape shape = scan_csv(run.dir + "/trials.csv");
  int sync_max = 0;
  std::vector<std::pair<int, std::string>> axes;  // e_rms_AXIS_UNIT columns (1-based) and their axis
  // The unit's suffix as the run's own column has it: e_rms_um -> "_um" (none: "").
  const std::string suffix = shape.columns.size() > 2 ? shape.columns[2].substr(5) : "";
  for (std::size_t c = 3; c < shape.columns.size(); ++c) {
    const std::string& name = shape.columns[c];
    if (text::starts_with(name, "e_max_sync")) sync_max = static_cast<int>(c) + 1;
    if (text::starts_with(name, "e_rms_") && !text::starts_with(name, "e_rms_sync")) {
      const std::string axis = name.substr(6, name.size() - 6 - suffix.size());
      axes.emplace_back(static_cast<int>(c) + 1, axis);
    }
  }
  if (sync_max == 0 || shape.rows < 1) return;
  Figure f{"synchronisation", "Synchronisation: each axis' e_rms and the skew e1 - e2 per trial", "", 900, 500, "", ""};
  std::string b = "  set title " + gp(l.title_head + "synchronisation error e1 - e2 and each axis' error per trial") + "\n";
  b += "  set xlabel 'trial'\n  set ylabel " + gp(with_unit("error", l.axis_u)) + "\n";
  b += "  set logscale y\n  set mytics 10\n  set grid mytics\n  set format y '%g'\n  set format x '%.0f'\n";
  if (shape.rows <= 30) b += "  set xtics 1\n";
  b += "  set key top right\n";
  const std::string data = "'trials.csv' skip 1";
  b += "  plot " + data + " using 1:" + std::to_string(sync_max) + " with linespoints ls 2 title 'sync e_max', \\\n";
  b += "       " + data + " using 1:" + std::to_string(sync_max + 1) + " with linespoints ls 1 title 'sync e_rms'";
  int style = 3;
  for (const auto& [col, axis] : axes) {
    b += ", \\\n       " + data + " using 1:" + std::to_string(col) + " with linespoints ls " + std::to_string(style) +
         " dt 2 title " + gp("e_rms " + axis);
    style = style == 3 ? 4 : 3;
  }
  f.body = b + "\n";
  figs.push_back(f);
}

// The law's frequency-domain convergence condition (convergence_condition.csv, written
// with the run): |Q(1 - L G)| against frequency with the unit line, and without Q where a
// Q-filter is set (the analogue of IterativeLearningControl2.jl's ilc_theorem).
void add_convergence_condition(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  if (!run.has_file(kConvergenceConditionCsv)) return;
  const CsvShape shape = scan_csv(run.dir + "/" + kConvergenceConditionCsv);
  if (shape.rows < 2) return;
  bool filtered = false;
  for (const auto& c : shape.columns) filtered = filtered || c == "unfiltered";
  Figure f{"convergence_condition", "Convergence condition: |Q(1 - L G)| against frequency (below 1: the error "
           "shrinks there every trial)", "", 900, 500, "", ""};
  std::string& b = f.body;
  b += "  set title " + gp(l.title_head + "trial-to-trial factor of the error, per frequency") + "\n";
  b += "  set xlabel 'frequency (rad/s)'\n  set ylabel 'factor per trial'\n";
  b += "  set logscale x\n  set grid xtics ytics mxtics\n  set key top left\n  set yrange [0:*]\n";
  b += "  plot " + gp(kConvergenceConditionCsv) + " skip 1 using 1:2 with lines ls 1 title '|Q (1 - L G)|', \\\n";
  if (filtered) b += "       '' skip 1 using 1:3 with lines ls 2 dt 2 title '|1 - L G| (without Q)', \\\n";
  b += "       1 with lines lc rgb '#000000' dt 3 title 'unit line'\n";
  f.note = "Computed by iterum check on the model the run used (the linear part of a motor loop). Above the unit "
           "line the error at that frequency grows from trial to trial.";
  figs.push_back(f);
}

}  // namespace iterum::supervisor::plots_detail
