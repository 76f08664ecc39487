// The report's signal figures (plots_style.hpp): the errors of several trials on one scale,
// reference and output, the control input against the plant's limits, the learned signal
// over trials as a heat map and the ripple spectrum of an identify_ripple run.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/text.hpp"
#include "supervisor/plots_style.hpp"

namespace iterum::supervisor::plots_detail {
namespace {
using text::format;

// Time columns of the learned map at most (each trial a row of the image).
constexpr long kMapColumns = 300;

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) {
    if (std::isfinite(x)) m = std::max(m, std::abs(x));
  }
  return m;
}

// "trials 1, 10 and 20"
std::string trial_list(const std::vector<const TrialRow*>& shown) {
  std::string s = shown.size() == 1 ? "trial" : "trials";
  for (std::size_t i = 0; i < shown.size(); ++i) {
    s += (i ? (i + 1 == shown.size() ? " and " : ", ") : " ") + std::to_string(shown[i]->trial);
  }
  return s;
}

// The trials a learning figure shows: a tune_pid run's learning trials only.
int learning_end(const RunData& run, const Labels& l, std::string& note) {
  const int end = learning_trials_end(run, l);
  if (!run.trials.empty() && end < run.trials.back().trial) {
    note = "Learning trials only: the validation trials after trial " + std::to_string(end) +
           " track other references (step_response shows them).";
  }
  return end;
}

}  // namespace

void add_error_overlay(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  std::string note;
  const auto shown = first_middle_last(run, learning_end(run, l, note));
  if (shown.size() < 2) return;  // one trial: tracking_error shows it
  const CsvShape sh = scan_csv(run.dir + "/" + trial_file("trial", shown.front()->trial));
  const int t = sh.index("time_s"), e = sh.index("error_");
  if (t <= 0 || e <= 0) return;
  const long step = thinning_step(sh.rows);
  Figure f{"error_overlay", "Tracking error of " + trial_list(shown) + " on one scale" + thinning_words(step), "", 900,
           500, "", {}};
  std::string& b = f.body;
  b += "  set title " + gp(l.title_head + "tracking error e = r - y, trials on one scale") + "\n";
  b += "  set xlabel 'time (s)'\n  set ylabel " + gp(with_unit("error e", l.axis_u)) + "\n";
  b += "  set key top right\n" + time_axis(sh, 10);
  b += "  plot ";
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const TrialRow& r = *shown[i];
    b += std::string(i ? ", \\\n       " : "") + gp(trial_file("trial", r.trial)) + " skip 1" + every_clause(step) +
         " using " + std::to_string(t) + ":" + std::to_string(e) + " with lines ls " + std::to_string(i % 4 + 1) +
         " title " + gp("trial " + std::to_string(r.trial) + " (e_max " + format("%.3g", r.e_max) + unit_suffix(l.u) + ")");
  }
  b += "\n";
  f.note = "All trials on the first's error scale: how much of the error learning removed." +
           (note.empty() ? "" : " " + note);
  figs.push_back(f);
}

void add_tracking(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  std::string note;
  const auto all = first_middle_last(run, learning_end(run, l, note));
  if (all.empty()) return;
  std::vector<const TrialRow*> shown{all.front()};
  if (all.back() != all.front()) shown.push_back(all.back());
  const CsvShape sh = scan_csv(run.dir + "/" + trial_file("trial", shown.back()->trial));
  const int t = sh.index("time_s"), r = sh.index("reference_"), y = sh.output_column();
  const int adj = sh.index("adjusted_reference_");
  if (t <= 0 || r <= 0 || y <= 0) return;
  // The reference the loop was given differs from r where the learning adjusts it.
  bool adjusted = false;
  for (const char* x : {"x_ilc_", "x_rbf_"}) {
    const int c = sh.index(x);
    adjusted = adjusted || (c > 0 && sh.nonzero[static_cast<std::size_t>(c - 1)]);
  }
  const long step = thinning_step(sh.rows);
  const int n = static_cast<int>(shown.size());
  Figure f{"tracking", "Reference and " + l.output + " of " + trial_list(shown) + thinning_words(step), "", 900,
           n == 1 ? 450 : 720, "", {}};
  std::string& b = f.body;
  b += "  set multiplot layout " + std::to_string(n) + ",1 title " +
       gp(l.title_head + "reference r and " + l.output + " y") + "\n";
  b += "  set lmargin 12\n  set rmargin 3\n  set key top left\n" + time_axis(sh, 10);
  b += "  set ylabel " + gp(with_unit(l.output, l.axis_u)) + "\n";
  for (int i = 0; i < n; ++i) {
    const std::string file = gp(trial_file("trial", shown[static_cast<std::size_t>(i)]->trial));
    const std::string every = " skip 1" + every_clause(step) + " using " + std::to_string(t) + ":";
    b += "  set title " + gp("trial " + std::to_string(shown[static_cast<std::size_t>(i)]->trial)) + "\n";
    b += i + 1 == n ? "  set xlabel 'time (s)'\n" : "  unset xlabel\n";
    b += "  plot " + file + every + std::to_string(r) + " with lines ls 4 dt 2 title 'reference r', \\\n";
    if (adjusted && adj > 0 && i + 1 == n) {
      b += "       " + file + every + std::to_string(adj) + " with lines ls 3 title 'adjusted reference (r + learned)', \\\n";
    }
    b += "       " + file + every + std::to_string(y) + " with lines ls 1 title " + gp(l.output + " y") + "\n";
  }
  b += "  unset multiplot\n";
  f.note = "The error between them is in tracking_error and error_overlay." + (note.empty() ? "" : " " + note);
  figs.push_back(f);
}

void add_input(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  if (run.trials.empty() || run.last_trial.rows <= 0) return;
  const TrialRow& last = run.trials.back();
  const CsvShape& sh = run.last_trial;
  const int t = sh.index("time_s"), u = sh.input_column();
  if (t <= 0 || u <= 0) return;
  const long step = thinning_step(sh.rows);
  const double peak = max_abs(read_columns(run.dir + "/" + trial_file("trial", last.trial), {u}, 1)[0]);
  const double limit = l.cfg.input_max;
  // A limit far above the input squeezes it flat: then a second panel on the input's own scale.
  const bool own_scale = limit > 0 && peak < 0.25 * limit;
  const int n = own_scale ? 2 : 1;
  Figure f{"input", "Control input u of trial " + std::to_string(last.trial) +
                        (limit > 0 ? " against the plant's input limit" : " (no input limit configured)") +
                        thinning_words(step), "", 900, n == 1 ? 450 : 720, "", {}};
  std::string& b = f.body;
  const std::string file = gp(trial_file("trial", last.trial));
  const std::string plot_u = "  plot " + file + " skip 1" + every_clause(step) + " using " + std::to_string(t) + ":" +
                             std::to_string(u) + " with lines ls 1 title " + gp(l.input + " u");
  b += "  set multiplot layout " + std::to_string(n) + ",1 title " +
       gp(l.title_head + l.input + ", trial " + std::to_string(last.trial)) + "\n";
  b += "  set lmargin 12\n  set rmargin 3\n  set key top right\n" + time_axis(sh, 10);
  b += "  set ylabel " + gp(with_unit("input u", l.input_u)) + "\n";
  if (limit > 0) {
    const std::string lim = format("%.10g", limit);
    b += "  set title " + gp("against the input limit |u| <= " + format("%g", limit) + unit_suffix(l.input_u)) + "\n";
    b += n == 1 ? "  set xlabel 'time (s)'\n" : "  unset xlabel\n";
    b += "  set yrange [" + format("%.10g", -1.15 * limit) + ":" + format("%.10g", 1.15 * limit) + "]\n";
    b += plot_u + ", \\\n       " + lim + " with lines ls 2 dt 2 title 'input limit', \\\n       -" + lim +
         " with lines ls 2 dt 2 notitle\n";
    if (own_scale) {
      b += "  set autoscale y\n  set title 'on its own scale'\n  set xlabel 'time (s)'\n" + plot_u + "\n";
    }
  } else {
    b += "  set title 'no input limit configured'\n  set xlabel 'time (s)'\n" + plot_u + "\n";
  }
  b += "  unset multiplot\n";
  std::string& no = f.note;
  no = "Peak |u| = " + format("%.4g", peak) + unit_suffix(l.input_u);
  if (limit > 0) no += " (" + format("%.3g", 100 * peak / limit) + " % of the limit)";
  no += last.saturated > 0 ? "; the plant saturated the input in " + std::to_string(last.saturated) + " samples of this trial."
                           : ".";
  if (!l.cfg.known) {
    no += " Limits unknown: the run's config could not be read.";
  } else if (limit <= 0) {
    no += " No input limit configured (plant.limits.input_max).";
  }
  if (l.cfg.force_max_N > 0) {
    no += " Force limit " + format("%g", l.cfg.force_max_N) + " N: on the drive's force, not drawn on the input axis.";
  }
  figs.push_back(f);
}

void add_learned_map(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  if (l.cfg.known && !l.cfg.learns) return;
  std::string note;
  const int end = learning_end(run, l, note);
  std::vector<const TrialRow*> trials;
  for (const auto& r : run.trials) {
    if (r.trial <= end && run.has_file(trial_file("trial", r.trial))) trials.push_back(&r);
  }
  if (trials.size() < 2) return;
  // What the run learns: the reference offsets when any is not zero, else a feedforward that
  // changes from trial to trial (a learned input; a fixed feedforward is the same every trial).
  const auto shown = first_middle_last(run, end);
  std::vector<CsvShape> shapes;
  for (const auto* r : shown) shapes.push_back(scan_csv(run.dir + "/" + trial_file("trial", r->trial)));
  const CsvShape& sh = shapes.front();
  const int t = sh.index("time_s");
  if (t <= 0) return;
  std::vector<int> cols;
  for (const char* prefix : {"x_ilc_", "x_rbf_"}) {
    const int c = sh.index(prefix);
    bool nonzero = false;
    for (const auto& s : shapes) nonzero = nonzero || (c > 0 && s.index(prefix) == c && s.nonzero[static_cast<std::size_t>(c - 1)]);
    if (nonzero) cols.push_back(c);
  }
  if (cols.empty()) {
    const int ff = sh.index("feedforward_");
    if (ff <= 0) return;
    const auto a = read_columns(run.dir + "/" + trial_file("trial", shown.front()->trial), {ff}, 1)[0];
    const auto z = read_columns(run.dir + "/" + trial_file("trial", shown.back()->trial), {ff}, 1)[0];
    if (a == z) return;  // the same every trial: nothing learned
    cols.push_back(ff);
  }
  const long step = std::max(1L, (sh.rows + kMapColumns - 1) / kMapColumns);
  const int n = static_cast<int>(cols.size());
  Figure f{"learned_map", "", "", 900, n == 1 ? 500 : 820, "", {}};
  std::string& b = f.body;
  b += "  set multiplot layout " + std::to_string(n) + ",1 title " + gp(l.title_head + "learned signal over trials") + "\n";
  b += "  set lmargin 12\n  set rmargin 16\n  unset key\n  set ylabel 'trial'\n  set xlabel 'time (s)'\n" + time_axis(sh, 10);
  b += "  set yrange [" + std::to_string(trials.front()->trial - 0.5) + ":" + std::to_string(trials.back()->trial + 0.5) +
       "]\n";
  if (trials.size() <= 30) b += "  set ytics 1\n";
  b += "  set grid noxtics noytics\n  set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')\n";
  std::vector<std::string> names;
  for (const int c : cols) {
    const std::string col = sh.columns[static_cast<std::size_t>(c - 1)];
    const bool ff = text::starts_with(col, "feedforward_");
    const std::string prefix = ff ? "feedforward_" : col.substr(0, 6);
    const std::string cu = column_unit(col, prefix, l);
    const std::string name = ff ? "learned feedforward" : prefix == "x_ilc_" ? "x_ILC (reference offset)"
                                                                             : "x_RBF (reference offset)";
    names.push_back(name);
    // The matrix gnuplot reads: a first row of the times, then a row per trial.
    std::string csv;
    std::vector<std::vector<double>> rows;
    std::vector<double> times;
    double m = 0;
    for (const auto* r : trials) {
      auto v = read_columns(run.dir + "/" + trial_file("trial", r->trial), {t, c}, step);
      if (times.empty()) times = v[0];
      v[1].resize(times.size(), NAN);  // a shorter (interrupted) trial: the rest blank
      m = std::max(m, max_abs(v[1]));
      rows.push_back(std::move(v[1]));
    }
    csv += std::to_string(times.size());
    for (double x : times) csv += "," + format("%.8g", x);
    csv += "\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      csv += std::to_string(trials[i]->trial);
      for (double x : rows[i]) csv += std::isfinite(x) ? "," + format("%.6g", x) : ",NaN";
      csv += "\n";
    }
    const std::string file = "learned_map_" + col + ".csv";
    f.data_files.emplace_back(file, csv);
    const std::string range = format("%.6g", m > 0 ? m : 1.0);
    b += "  set title " + gp(name) + "\n  set cblabel " + gp(with_unit(name.substr(0, name.find(" (")), cu)) + "\n";
    b += "  set cbrange [-" + range + ":" + range + "]\n";
    // SVG: a rectangle per pixel (the svg terminal would embed the image as a PNG).
    const std::string map = "  plot " + gp(file) + " nonuniform matrix using 1:2:3 with image";
    b += "  if (GPVAL_TERM eq 'svg') {\n  " + map + " pixels notitle\n  } else {\n  " + map + " notitle\n  }\n";
  }
  b += "  unset multiplot\n";
  f.caption = "Learned signal over trials: " + names.front() + (n > 1 ? " and " + names.back() : "") + ", trial x time";
  const long samples_per_column = step;
  f.note = "Colour: the signal's value (white zero); one row per trial" +
           std::string(samples_per_column > 1 ? ", every " + std::to_string(samples_per_column) + " samples a column" : "") +
           " (the data: learned_map_*.csv)." + (note.empty() ? "" : " " + note);
  figs.push_back(f);
}

void add_spectrum(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  if (!run.has_file(kRippleSpectrumCsv)) return;
  const CsvShape sh = scan_csv(run.dir + "/" + kRippleSpectrumCsv);
  if (sh.rows < 2 || sh.columns.size() < 2) return;
  struct Peak {
    double f, a, period;
  };
  std::vector<Peak> peaks;
  try {
    const auto j = nlohmann::json::parse(read_text_file(run.dir + "/" + kIdentificationJson));
    for (const auto& p : j.at("peaks")) {
      peaks.push_back({p.at("frequency_per_mm").get<double>(), p.at("amplitude_V").get<double>(),
                       p.at("period_mm").get<double>()});
    }
  } catch (const std::exception&) {
    // no identification.json or no peaks in it: the spectrum alone
  }
  double top_f = 0, top_a = 0;
  for (const auto& p : peaks) {
    top_f = std::max(top_f, p.f);
    top_a = std::max(top_a, p.a);
  }
  const std::string fu = text::starts_with(sh.columns[0], "frequency_per_mm") ? "1/mm" : "1/m";
  const std::string au = column_unit(sh.columns[1], "amplitude_", l);
  Figure f{"spectrum", "Ripple spectrum: the control input's amplitude against spatial frequency, the peaks found marked",
           "", 900, 500, "", {}};
  std::string& b = f.body;
  b += "  set title " + gp(l.title_head + "spectrum of the control input on a position grid (section 2.3)") + "\n";
  b += "  set xlabel " + gp(with_unit("spatial frequency", fu)) + "\n";
  b += "  set ylabel " + gp(with_unit("amplitude of u", au)) + "\n";
  b += "  set key top right\n  set logscale y\n  set format y '%g'\n";
  if (top_f > 0) b += "  set xrange [0:" + format("%.6g", 3 * top_f) + "]\n";
  if (top_a > 0) b += "  set yrange [" + format("%.6g", top_a * 1e-4) + ":" + format("%.6g", top_a * 3) + "]\n";
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    const auto& p = peaks[i];
    b += "  set label " + std::to_string(i + 1) + " " +
         gp("period " + format("%.2f mm", p.period) + " (" + format("%.3g", p.a) + unit_suffix(au) + ")") + " at " +
         format("%.8g", p.f) + "," + format("%.8g", p.a) + " point pt 7 ps 1.2 lc rgb '#c0392b' offset 1,0.8\n";
  }
  b += "  plot " + gp(kRippleSpectrumCsv) + " skip 1 using 1:($2 > 0 ? $2 : NaN) with lines ls 1 title 'amplitude'\n";
  f.note = peaks.empty() ? "No spectral peak found (identification.json)."
                         : "Marked: the peaks identification.json lists, labelled with their period in position; the "
                           "strongest, " + format("%.2f mm", peaks.front().period) + ", is the ripple's period.";
  figs.push_back(f);
}

}  // namespace iterum::supervisor::plots_detail
