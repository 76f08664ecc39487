#include "supervisor/reproduction.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/text.hpp"
#include "supervisor/convergence.hpp"
#include "supervisor/run_reader.hpp"

namespace iterum::supervisor {
namespace fs = std::filesystem;
using config::ThesisFigure;  // not the report's display row

namespace {

using text::format;
using text::md;
using text::pretty_unit;
using text::trim;

// trials.csv's rows, read by the run reader; false (and why) when it has none.
bool read_trials(const fs::path& dir, RunData& run, std::string& why) {
  run = read_run(dir.string());
  if (!run.has_trials_csv) {
    why = "no " + (dir / "trials.csv").string();
    return false;
  }
  if (run.trials.empty()) {
    why = "trials.csv has no trial";
    return false;
  }
  return true;
}

// One TERM of a figure's `ours`.
bool read_term(const fs::path& results_dir, const std::string& term_text, double& value, std::string& why) {
  std::string term = trim(term_text);
  fs::path dir = results_dir;
  if (const auto p = term.find("::"); p != std::string::npos) {
    dir = results_dir.parent_path() / term.substr(0, p);
    term = term.substr(p + 2);
    if (!fs::is_directory(dir)) {
      why = "needs the results of " + dir.filename().string() + " (iterum reproduce runs it)";
      return false;
    }
  }
  if (const auto at = term.find('@'); at != std::string::npos && term.find(".json:") == std::string::npos) {
    RunData run;
    if (!read_trials(dir, run, why)) return false;
    const std::string which = term.substr(at + 1);
    int trial = run.trials.front().trial;  // "last": the highest trial number
    for (const auto& r : run.trials) trial = std::max(trial, r.trial);
    if (which != "last") trial = std::stoi(which);
    const TrialRow* row = run.find_trial(trial);
    if (!row) {
      why = "trial " + which + " did not run";
      return false;
    }
    value = term.rfind("e_max", 0) == 0 ? row->e_max : row->e_rms;
    return true;
  }
  const auto colon = term.find(':');
  const fs::path file = dir / term.substr(0, colon);
  std::ifstream in(file);
  if (!in) {
    why = "no " + file.string();
    return false;
  }
  try {
    const auto j = nlohmann::json::parse(in);
    const auto& v = j.at(nlohmann::json::json_pointer(term.substr(colon + 1)));
    if (v.is_boolean()) {
      value = v.get<bool>() ? 1.0 : 0.0;
    } else {
      value = v.get<double>();
    }
    return true;
  } catch (const std::exception& e) {
    why = file.filename().string() + ": " + term.substr(colon + 1) + ": " + e.what();
    return false;
  }
}

std::string number(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "NaN" : (v > 0 ? "∞" : "−∞");
  return format("%.4g", v);
}

const char* chapter_title(int c) {
  switch (c) {
    case 2: return "Chapter 2: adaptive feedforward compensation of force ripple (PMLM)";
    case 3: return "Chapter 3: reference adjustment by RBF network and ILC (PMLM)";
    case 4: return "Chapter 4: PID auto-tuning through ILC (LPM)";
    case 5: return "Chapter 5: repetitive control of a time-delay plant";
    case 6: return "Chapter 6: predictive ILC (injection-moulding ram)";
  }
  return "Other";
}

}  // namespace

std::string verdict_of(const ThesisFigure& f, double ours, double* difference) {
  const double d = f.value != 0.0 ? (ours - f.value) / std::abs(f.value) : ours - f.value;
  if (difference) *difference = d;
  if (!std::isfinite(ours)) return "not reproduced";
  switch (f.check) {
    case ThesisFigure::Check::kCalibrated:
      return "calibrated";
    // A one-sided claim ("shorter", "diverges") is met or not: a bound, not a value reproduced.
    case ThesisFigure::Check::kAbove:
      return ours > f.value ? "within bound" : "outside bound";
    case ThesisFigure::Check::kBelow:
      return ours < f.value ? "within bound" : "outside bound";
    case ThesisFigure::Check::kValue:
      break;
  }
  const double a = std::abs(d);
  return a <= f.tolerance ? "reproduced" : a <= 3.0 * f.tolerance ? "close" : "not reproduced";
}

std::vector<FigureOutcome> evaluate_thesis_figures(const std::string& results_dir, const config::ThesisConfig& t) {
  std::vector<FigureOutcome> out;
  const fs::path dir = fs::absolute(results_dir).lexically_normal();
  for (const auto& f : t.figures) {
    FigureOutcome o;
    o.figure = f;
    const auto sep = f.ours.find(" / ");
    double a = 0.0, b = 1.0;
    o.available = read_term(dir, sep == std::string::npos ? f.ours : f.ours.substr(0, sep), a, o.missing) &&
                  (sep == std::string::npos || read_term(dir, f.ours.substr(sep + 3), b, o.missing));
    if (o.available) {
      o.ours = a / b;
      o.verdict = verdict_of(f, o.ours, &o.difference);
    } else {
      o.verdict = "unavailable";
    }
    out.push_back(o);
  }
  return out;
}

ReportInputs report_inputs(const std::string& results_dir, const config::ThesisConfig& t,
                           const config::ExperimentConfig* cfg) {
  ReportInputs in;
  if (cfg) {
    in.plots = plot_config(*cfg);
    const auto r = check_convergence(*cfg);
    if (r.applies) {
      for (const auto& f : r.figures) in.convergence.push_back(f.name + ": " + format("%.7g", f.value) + " (" + f.meaning + ")");
      for (const auto& w : r.warnings) in.convergence.push_back("warning: " + w);
      in.convergence.push_back(std::string("verdict: ") + (r.converges ? "converges" : "does NOT converge"));
    }
  }
  for (const auto& o : evaluate_thesis_figures(results_dir, t)) {
    if (!o.available) continue;
    const auto& f = o.figure;
    in.thesis_figures.push_back({f.label + (f.source.empty() ? "" : " (" + f.source + ")"), f.value, o.ours, f.unit,
                                 o.verdict, f.note});
  }
  return in;
}

std::string reproduction_markdown(const std::vector<ExperimentOutcome>& runs, const std::string& command,
                                  const std::string& machine, double total_wall_s, const std::string& notes_markdown,
                                  const std::string& link_base) {
  std::map<std::string, int> tally;
  int total = 0;
  for (const auto& r : runs) {
    for (const auto& f : r.figures) {
      ++tally[f.verdict];
      ++total;
    }
  }
  std::string s = "# Reproduction: thesis vs Iterum\n\n";
  s += "Generated by `" + command + "` on " + machine + " in " + format("%.0f", total_wall_s) +
       " s; do not edit by hand: the figures come from each config's `thesis:` section and the runs "
       "below, the analysis at the end from `docs/reproduction-notes.md`.\n\n";
  s += "Verdicts: **reproduced** within the figure's tolerance (default 10 %), **close** within three times it, "
       "**not reproduced** beyond (the reason is given), **within bound** / **outside bound**: a one-sided "
       "claim of the thesis (\"shorter\", \"grows\", \"< 0.1\") met or not, **calibrated**: a value a config "
       "choice was made to match, where the thesis is silent (not evidence).\n\n";
  s += "Tally: " + std::to_string(total) + " figures";
  for (const char* v : {"reproduced", "close", "not reproduced", "within bound", "outside bound", "calibrated",
                        "unavailable"}) {
    if (tally.count(v)) s += ", " + std::to_string(tally[v]) + " " + v;
  }
  s += ".\n";

  std::map<int, std::vector<const ExperimentOutcome*>> by_chapter;
  for (const auto& r : runs) by_chapter[r.thesis.chapter].push_back(&r);
  for (const auto& [chapter, list] : by_chapter) {
    s += "\n## " + std::string(chapter_title(chapter)) + "\n\n";
    s += "| experiment | figure | thesis | ours | difference | verdict | why |\n|---|---|---:|---:|---:|---|---|\n";
    for (const auto* r : list) {
      for (const auto& o : r->figures) {
        const auto& f = o.figure;
        const std::string u = pretty_unit(f.unit).empty() ? "" : " " + pretty_unit(f.unit);
        const std::string cmp = f.check == ThesisFigure::Check::kAbove   ? "> "
                                : f.check == ThesisFigure::Check::kBelow ? "< "
                                                                         : "";
        std::string diff = "";
        if (o.available && f.check == ThesisFigure::Check::kValue) {
          diff = f.value != 0.0 ? format("%+.1f %%", 100.0 * o.difference) : format("%+.3g", o.difference);
        }
        std::string label = f.label + (f.source.empty() ? "" : " (" + f.source + ")");
        std::string why = o.available ? f.note : o.missing;
        s += "| `" + r->name + "` | " + md(label) + " | " + cmp + number(f.value) + u + " | " +
             (o.available ? number(o.ours) + u : "—") + " | " + diff + " | " + o.verdict + " | " + md(why) + " |\n";
      }
    }
    s += "\nRuns: ";
    bool first = true;
    for (const auto* r : list) {
      const std::string dir = link_base.empty() ? r->results_dir : link_base + "/" + fs::path(r->results_dir).filename().string();
      s += std::string(first ? "" : ", ") + "[" + r->name + "](" + dir + "/report.md)" +
           (r->exit_status == 0 ? "" : " (exit " + std::to_string(r->exit_status) + ")");
      first = false;
    }
    s += " (report, plots: convergence.png, tracking_error.png, learned_signals.png, estimates.png where they apply).\n";
  }
  if (!notes_markdown.empty()) s += "\n---\n\n" + notes_markdown;
  return s;
}

}  // namespace iterum::supervisor
