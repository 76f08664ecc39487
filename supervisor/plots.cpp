#include "supervisor/plots.hpp"

#include <unistd.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/child_process.hpp"
#include "core/text.hpp"
#include "core/config.hpp"
#include "supervisor/plots_style.hpp"
#include "supervisor/results.hpp"

namespace iterum::supervisor {
namespace plots_detail {
using text::format;
using text::pretty_unit;

std::string gp(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "''";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string with_unit(const std::string& text, const std::string& unit) {
  return unit.empty() ? text : text + " (" + unit + ")";
}

std::string unit_suffix(const std::string& unit) { return unit.empty() ? "" : " " + unit; }

// (gnuplot's own choice of tics crowds a half-width panel.)
std::string time_axis(const CsvShape& s, int count) {
  const double span = s.last - s.first;
  if (!(span > 0) || !std::isfinite(span)) return {};
  const double raw = span / count, p = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw <= p ? p : raw <= 2 * p ? 2 * p : raw <= 5 * p ? 5 * p : 10 * p;
  return "  set xrange [" + format("%.10g", s.first) + ":" + format("%.10g", s.last) + "]\n  set xtics " +
         format("%.10g", step) + "\n  set mxtics 2\n";
}

void layout(int n, int& rows, int& cols) {
  cols = n <= 2 ? 1 : 2;
  rows = (n + cols - 1) / cols;
}

long thinning_step(long rows) {
  return rows < kThinFrom ? 1 : (rows + kThinnedPoints - 1) / kThinnedPoints;
}

std::string every_clause(long step) { return step <= 1 ? "" : " every " + std::to_string(step); }

std::string thinning_words(long step) {
  if (step <= 1) return "";
  const long last = step % 10, tens = step % 100 / 10;
  const char* th = tens == 1 || last > 3 || last == 0 ? "th" : last == 1 ? "st" : last == 2 ? "nd" : "rd";
  return " (every " + std::to_string(step) + th + " sample drawn)";
}

std::vector<const TrialRow*> first_middle_last(const RunData& run, int up_to) {
  std::vector<const TrialRow*> trials, shown;
  for (const auto& r : run.trials) {
    if (r.trial <= up_to) trials.push_back(&r);
  }
  if (trials.empty()) return shown;
  for (const auto* r : {trials.front(), trials[(trials.size() - 1) / 2], trials.back()}) {
    if (run.has_file(trial_file("trial", r->trial)) && std::find(shown.begin(), shown.end(), r) == shown.end()) {
      shown.push_back(r);
    }
  }
  return shown;
}

std::string column_unit(const std::string& column, const std::string& prefix, const Labels& l) {
  if (!text::starts_with(column, prefix)) return {};
  const std::string raw = column.substr(prefix.size());
  if (raw == "1") return "plant output units";
  if (raw == "V" && l.cfg.lti) return "plant input units";  // an LTI plant's input is unitless
  return pretty_unit(raw);
}

int learning_trials_end(const RunData& run, const Labels& l) {
  if (run.trials.empty()) return 0;
  const int last = run.trials.back().trial;
  if (l.cfg.known) return l.cfg.tune_pid ? std::min(l.cfg.learning_trials, last) : last;
  // Without the config: pid_tuning.json marks a tune_pid run, its validation trials the last ones.
  return run.has_file("pid_tuning.json") ? std::max(0, last - config::TuningConfig::kValidationTrials) : last;
}

}  // namespace plots_detail

namespace {
namespace fs = std::filesystem;
using namespace plots_detail;
using text::format;
using text::pretty_unit;

constexpr const char* kMissingGnuplot = "gnuplot not found: no plots (apt-get install gnuplot-nox)";
constexpr int kGnuplotTimeoutS = 60;  // per figure; a hung gnuplot is killed, the report goes on

// Style every figure starts from.
const char* kStyle =
    "  reset\n"
    "  set encoding utf8\n"
    "  set datafile separator ','\n"
    "  set grid xtics ytics lc rgb '#d8d8d8' lw 1 dt 1\n"
    "  set border lc rgb '#404040'\n"
    "  set key opaque box lc rgb '#c0c0c0' samplen 2.5\n"
    "  set style line 1 lc rgb '#1f5fa8' lw 1.6 pt 7 ps 0.9\n"
    "  set style line 2 lc rgb '#c0392b' lw 1.6 pt 5 ps 0.9\n"
    "  set style line 3 lc rgb '#2e8b57' lw 1.6 pt 9 ps 0.9\n"
    "  set style line 4 lc rgb '#8e44ad' lw 1.6 pt 11 ps 0.9\n";

std::string figure_block(const Figure& f) {
  const std::string size = std::to_string(f.width) + "," + std::to_string(f.height);
  std::string s = "if (fig eq 'all' || fig eq '" + f.name + "') {\n";
  s += kStyle;
  s += "  if (use_cairo) {\n    set terminal pngcairo size " + size +
       " noenhanced font 'Sans,10' linewidth 1\n  } else {\n    set terminal png size " + size +
       " noenhanced\n  }\n";
  s += "  set output prefix.'" + f.name + ".png'\n" + f.body + "  set output\n";
  s += kStyle;
  s += "  set terminal svg size " + size + " dynamic noenhanced font 'Sans,11' background rgb 'white'\n";
  s += "  set output prefix.'" + f.name + ".svg'\n" + f.body + "  set output\n";
  return s + "}\n";
}

// The tracking error of the first, middle and last trials (those with a per-sample file).
void add_tracking_error(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  const std::vector<const TrialRow*> shown = first_middle_last(run);
  if (shown.empty()) return;
  const CsvShape sh = scan_csv(run.dir + "/" + trial_file("trial", shown.front()->trial));
  const int t = sh.index("time_s"), e = sh.index("error_");
  if (t <= 0 || e <= 0) return;
  const int n = static_cast<int>(shown.size());
  Figure f{"tracking_error", "Tracking error of trials", "", 900, n == 1 ? 450 : 120 + 230 * n, "", ""};
  for (std::size_t i = 0; i < shown.size(); ++i) {
    f.caption += (i ? (i + 1 == shown.size() ? " and " : ", ") : " ") + std::to_string(shown[i]->trial);
  }
  std::string& b = f.body;
  b += "  set multiplot layout " + std::to_string(n) + ",1 title " + gp(l.title_head + "tracking error e = r - y") + "\n";
  b += "  set lmargin 12\n  set rmargin 3\n  unset key\n" + time_axis(sh, 10);
  for (int i = 0; i < n; ++i) {
    const TrialRow& r = *shown[static_cast<std::size_t>(i)];
    b += "  set title " + gp("trial " + std::to_string(r.trial) + ":  e_max = " + format("%.4g", r.e_max) +
                             unit_suffix(l.u) + ",  e_rms = " + format("%.4g", r.e_rms) + unit_suffix(l.u)) + "\n";
    b += "  set ylabel " + gp(with_unit("error", l.axis_u)) + "\n";
    b += i + 1 == n ? "  set xlabel 'time (s)'\n" : "  unset xlabel\n";
    b += "  plot " + gp(trial_file("trial", r.trial)) + " skip 1 using " + std::to_string(t) + ":" + std::to_string(e) +
         " with lines ls " + std::to_string(i % 4 + 1) + " notitle\n";
  }
  b += "  unset multiplot\n";
  f.note = "Each panel has its own error scale.";
  figs.push_back(f);
}

// Figure 3.12: the parts of the last trial's control, those not all zero.
void add_learned_signals(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  const CsvShape& last_shape = run.last_trial;
  if (run.trials.empty() || last_shape.rows <= 0) return;
  const int last = run.trials.back().trial;
  struct Part {
    const char* prefix;
    const char* title;
  };
  // Figure 3.12's order: X_RBF, X_ILC, feedback, feedforward.
  const Part parts[] = {{"x_rbf_", "x_RBF: RBF network's adjustment of the reference"},
                        {"x_ilc_", "x_ILC: ILC's adjustment of the reference"},
                        {"feedback_", "feedback controller output"},
                        {"feedforward_", "feedforward controller output"}};
  std::vector<std::pair<int, const Part*>> drawn;
  std::vector<std::string> zero;
  for (const auto& p : parts) {
    const int c = last_shape.index(p.prefix);
    if (c == 0) continue;
    if (last_shape.nonzero[static_cast<std::size_t>(c - 1)]) {
      drawn.emplace_back(c, &p);
    } else {
      zero.push_back(last_shape.columns[static_cast<std::size_t>(c - 1)]);
    }
  }
  const int t = last_shape.index("time_s");
  if (drawn.empty() || t <= 0) return;
  int rows = 1, cols = 1;
  layout(static_cast<int>(drawn.size()), rows, cols);
  Figure f{"learned_signals", "Parts of the control of trial " + std::to_string(last), "", 900,
           rows == 1 ? 450 : 320 * rows, "", ""};
  std::string& b = f.body;
  b += "  set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " title " +
       gp(l.title_head + "parts of the control, trial " + std::to_string(last)) + "\n";
  b += "  set lmargin 12\n  set rmargin 3\n  set xlabel 'time (s)'\n  unset key\n" +
       time_axis(last_shape, cols == 1 ? 10 : 5);
  int i = 0;
  for (const auto& [c, p] : drawn) {
    const std::string col = last_shape.columns[static_cast<std::size_t>(c - 1)];
    const std::string raw = col.substr(std::string(p->prefix).size());
    const std::string cu = raw == "1" ? "plant output units" : pretty_unit(raw);
    b += "  set title " + gp(p->title) + "\n  set ylabel " +
         gp(with_unit(col.substr(0, std::string(p->prefix).size() - 1), cu)) + "\n";
    b += "  plot " + gp(trial_file("trial", last)) + " skip 1 using " + std::to_string(t) + ":" + std::to_string(c) +
         " with lines ls " + std::to_string(i++ % 4 + 1) + " notitle\n";
  }
  b += "  unset multiplot\n";
  if (!zero.empty()) {
    f.note = "All zero in trial " + std::to_string(last) + ", not drawn:";
    for (const auto& z : zero) f.note += " " + z;
    f.note += ".";
  }
  figs.push_back(f);
}

// Figure 2.11: the online estimates over the last trial that has them.
void add_estimates(const RunData& run, const Labels& l, FigurePlan& plan) {
  std::string est_file;
  for (auto it = run.trials.rbegin(); it != run.trials.rend() && est_file.empty(); ++it) {
    if (run.has_file(trial_file("estimates", it->trial))) est_file = trial_file("estimates", it->trial);
  }
  if (est_file.empty()) return;
  const CsvShape es = scan_csv(run.dir + "/" + est_file);
  const int t = es.index("time_s");
  const int n = static_cast<int>(es.columns.size()) - 1;
  if (t != 1 || n <= 0 || es.rows <= 0) return;
  const auto& sum = run.summary;
  const auto fe = sum.find("final_estimates");
  int rows = 1, cols = 1;
  layout(n, rows, cols);
  const std::string trial_no = est_file.substr(10, est_file.size() - 14);
  Figure f{"estimates", "Online estimates over trial " + std::to_string(std::atoi(trial_no.c_str())), "", 900,
           rows == 1 ? 450 : 320 * rows, "", ""};
  std::string& b = f.body;
  b += "  set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " title " +
       gp(l.title_head + "online estimates, trial " + std::to_string(std::atoi(trial_no.c_str()))) + "\n";
  b += "  set lmargin 12\n  set rmargin 3\n  set xlabel 'time (s)'\n  unset key\n" + time_axis(es, cols == 1 ? 10 : 5);
  for (int c = 2; c <= n + 1; ++c) {
    const std::string col = es.columns[static_cast<std::size_t>(c - 1)];
    const auto [name, cu] = estimate_name_unit(col);
    std::string title = "estimate of " + name;
    if (fe != sum.end() && fe->is_object() && fe->contains(col) && (*fe)[col].is_number()) {
      const double v = (*fe)[col].get<double>();
      title += ": final " + format("%.5g", v) + (cu.empty() ? "" : " " + cu);
      plan.final_estimates.emplace_back(name, format("%.6g", v) + unit_suffix(cu));
    }
    b += "  set title " + gp(title) + "\n  set ylabel " + gp(with_unit(name, cu)) + "\n";
    b += "  plot " + gp(est_file) + " skip 1 using 1:" + std::to_string(c) + " with lines ls " +
         std::to_string((c - 2) % 4 + 1) + " notitle\n";
  }
  b += "  unset multiplot\n";
  plan.figures.push_back(f);
}

// Figure 4.10: the PID tuner's step responses, PID1 and the tuned PID, on the same
// set-point sequence (validation trials 2 and 3; the last two unless the nonlinear
// equivalent's trial follows them).
void add_step_response(const RunData& run, const Labels& l, std::vector<Figure>& figs) {
  if (!run.has_file("pid_tuning.json") || run.trials.size() < 2) return;
  const int tuned = l.cfg.known && l.cfg.tune_pid ? l.cfg.learning_trials + 3 : run.trials.back().trial;
  const int pid1 = tuned - 1;
  const CsvShape a = scan_csv(run.dir + "/" + trial_file("trial", pid1));
  const int t = a.index("time_s"), ref = a.index("reference_"), pos = a.output_column();
  if (t <= 0 || ref <= 0 || pos <= 0 || !run.has_file(trial_file("trial", tuned))) return;
  const std::string pu = pretty_unit(a.columns[static_cast<std::size_t>(ref - 1)].substr(std::string("reference_").size()));
  Figure f{"step_response", "Step changes in set-point: PID1 and the tuned PID (Figure 4.10)", "", 900, 500, "", ""};
  std::string& b = f.body;
  b += "  set title " + gp(l.title_head + "step response, PID1 (trial " + std::to_string(pid1) + ") and tuned PID (trial " +
                           std::to_string(tuned) + ")") + "\n";
  b += "  set xlabel 'time (s)'\n  set ylabel " + gp(with_unit(l.output, pu)) + "\n  set key bottom right\n" +
       time_axis(a, 10);
  b += "  plot " + gp(trial_file("trial", pid1)) + " skip 1 using " + std::to_string(t) + ":" + std::to_string(ref) +
       " with lines ls 4 title 'set-point', \\\n       " + gp(trial_file("trial", pid1)) + " skip 1 using " +
       std::to_string(t) + ":" + std::to_string(pos) + " with lines ls 2 title 'PID1', \\\n       " +
       gp(trial_file("trial", tuned)) + " skip 1 using " + std::to_string(t) + ":" + std::to_string(pos) +
       " with lines ls 1 title 'tuned PID'\n";
  f.note = "Rise, settling and overshoot of each step are in pid_tuning.json.";
  figs.push_back(f);
}

// Runs `exe -e EXPR script` in `dir`; returns "" on success, else why it failed.
std::string run_gnuplot(const std::string& exe, const std::string& dir, const std::string& expr,
                        const std::string& script) {
  child_process::ChildOptions o;
  o.working_dir = dir;
  o.stdin_null = true;
  o.stdout_to = child_process::Output::kNull;
  o.stderr_to = child_process::Output::kCapture;
  child_process::Child c = child_process::spawn({exe, "-e", expr, script}, o);
  if (!c.started()) return c.error();
  const auto waited = c.wait_for(kGnuplotTimeoutS);
  if (!waited) {
    c.kill_and_wait();
    return "timed out after " + std::to_string(kGnuplotTimeoutS) + " s";
  }
  const int status = *waited;
  if (status == -1) return {};  // reaped elsewhere: the caller checks the output files
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {};
  // gnuplot's last message line says what went wrong.
  std::string last;
  for (const auto& line : text::split(c.captured(), '\n')) {
    if (line.find_first_not_of(" \t^") != std::string::npos) last = line;
  }
  const std::string why = WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                            : std::string("killed by signal ") + std::to_string(WTERMSIG(status));
  return last.empty() ? why : why + ": " + last;
}

}  // namespace

std::pair<std::string, std::string> estimate_name_unit(const std::string& col) {
  const auto us = col.find('_');
  if (us == std::string::npos) return {col, ""};
  const std::string name = col.substr(0, us);
  std::string rest = col.substr(us + 1);
  std::string num, den;
  if (text::starts_with(rest, "per_")) {
    den = rest.substr(4);
  } else if (const auto p = rest.find("_per_"); p != std::string::npos) {
    num = rest.substr(0, p);
    den = rest.substr(p + 5);
  } else {
    num = rest;
  }
  auto words = [](const std::string& s) {
    std::string out;
    for (const auto& w : text::split(s, '_')) {
      if (w.empty()) continue;
      std::string x = w;
      if (x.size() > 1 && x.back() == '2' && std::isalpha(static_cast<unsigned char>(x[x.size() - 2]))) {
        x = x.substr(0, x.size() - 1) + "\xC2\xB2";
      }
      out += (out.empty() ? "" : " ") + x;
    }
    return out;
  };
  std::string unit = num.empty() ? "1" : words(num);
  if (!den.empty()) {
    const std::string d = words(den);
    unit += "/" + (d.find(' ') != std::string::npos ? "(" + d + ")" : d);
  }
  return {name, num.empty() && den.empty() ? "" : unit};
}

PlotConfig plot_config(const config::ExperimentConfig& cfg) {
  PlotConfig p;
  p.known = true;
  p.learns = cfg.learning.law != config::LearningLaw::kNone;
  p.lti = cfg.plant.type == config::PlantType::kLti;
  p.input_max = cfg.plant.limits.input_max < 1e300 ? cfg.plant.limits.input_max : 0;
  p.force_max_N = cfg.plant.limits.force_N < 1e300 ? cfg.plant.limits.force_N : 0;
  p.tune_pid = cfg.task == config::Task::kTunePid;
  p.learning_trials = cfg.tuning.ilc_trials;
  return p;
}

FigurePlan plan_figures(const RunData& run, const PlotConfig& cfg) {
  Labels l;
  l.title_head = run.experiment.empty() ? "" : run.experiment + ": ";
  l.u = pretty_unit(run.unit);
  l.axis_u = run.unit == "1" ? "plant output units" : l.u;
  l.cfg = cfg;
  l.input_u = cfg.lti || run.unit == "1" ? "plant input units" : "V";
  l.output = cfg.lti || run.unit == "1" ? "output" : "position";
  l.input = "control input";
  // The names the config gave its signals (summary.json; the first axis').
  if (const auto it = run.summary.find("signals"); it != run.summary.end() && it->is_array() && !it->empty()) {
    const auto& sig = it->front();
    l.output = sig.value("output", l.output);
    l.input = sig.value("input", std::string("control")) == "control" ? l.input : sig.value("input", l.input);
    const std::string iu = sig.value("input_unit", std::string());
    if (!iu.empty()) l.input_u = iu == "1" ? "plant input units" : iu;
  }
  FigurePlan plan;
  add_convergence(run, l, plan.figures);
  add_synchronisation(run, l, plan.figures);
  add_convergence_condition(run, l, plan.figures);
  add_spectrum(run, l, plan.figures);
  add_tracking_error(run, l, plan.figures);
  add_error_overlay(run, l, plan.figures);
  add_tracking(run, l, plan.figures);
  add_input(run, l, plan.figures);
  add_learned_signals(run, l, plan.figures);
  add_learned_map(run, l, plan.figures);
  add_estimates(run, l, plan);
  add_step_response(run, l, plan.figures);
  return plan;
}

std::string gnuplot_script(const std::vector<Figure>& figures) {
  std::string script =
      "# Iterum's report plots. Redraw them all: cd into this directory, then `gnuplot report.gp`;\n"
      "# one: gnuplot -e \"fig='convergence'\" report.gp\n"
      "if (!exists('fig')) fig = 'all'\n"
      "if (!exists('prefix')) prefix = ''\n"
      "if (!exists('use_cairo')) use_cairo = strstrt(GPVAL_TERMINALS, 'pngcairo') > 0\n";
  for (const auto& f : figures) script += f.data;
  for (const auto& f : figures) script += figure_block(f);
  return script;
}

Drawing draw_figures(const std::string& dir, const std::vector<Figure>& figures, const std::string& gnuplot_executable,
                     const std::function<void(const std::string&)>& warn) {
  Drawing d;
  if (figures.empty()) return d;
  write_file_atomically(dir + "/report.gp", gnuplot_script(figures));
  for (const auto& f : figures) {
    for (const auto& [name, contents] : f.data_files) write_file_atomically(dir + "/" + name, contents);
  }
  const std::string exe = child_process::find_executable(gnuplot_executable);
  if (exe.empty()) {
    d.gnuplot_missing = true;
    warn(kMissingGnuplot);
    return d;
  }
  const std::string prefix = ".report-tmp" + std::to_string(::getpid()) + "-";
  std::error_code ec;
  d.all_drawn = true;
  for (const auto& f : figures) {
    const std::string why = run_gnuplot(exe, dir, "prefix='" + prefix + "'; fig='" + f.name + "'", "report.gp");
    bool ok = why.empty();
    for (const char* ext : {".png", ".svg"}) {
      const std::string tmp = dir + "/" + prefix + f.name + ext;
      if (ok && fs::is_regular_file(tmp, ec) && fs::file_size(tmp, ec) > 0) {
        fs::rename(tmp, dir + "/" + f.name + ext, ec);
        if (ec) ok = false;
      } else {
        ok = false;
      }
      fs::remove(tmp, ec);  // what a failed run left behind
    }
    if (ok) {
      d.drawn.push_back(&f);
      d.files.push_back(f.name + ".png");
      d.files.push_back(f.name + ".svg");
    } else {
      d.all_drawn = false;
      warn("report: plot " + f.name + " not drawn: " + (why.empty() ? "gnuplot wrote no file" : why));
    }
  }
  return d;
}

}  // namespace iterum::supervisor
