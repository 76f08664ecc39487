#include "supervisor/report.hpp"

#include <sched.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "core/log.hpp"
#include "core/text.hpp"
#include "supervisor/plots.hpp"
#include "supervisor/render.hpp"
#include "supervisor/results.hpp"
#include "supervisor/run_reader.hpp"

namespace iterum::supervisor {
namespace {
namespace fs = std::filesystem;
using text::format;
using text::pretty_unit;

struct Machine {
  std::string host = "unknown", cpu = "unknown", system;
  long cpus = 0;
};

Machine machine() {
  Machine m;
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) == 0 && host[0]) m.host = host;
  cpu_set_t set;
  CPU_ZERO(&set);
  m.cpus = ::sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : ::sysconf(_SC_NPROCESSORS_ONLN);
  std::istringstream in(read_text_file("/proc/cpuinfo"));
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(key.find_last_not_of(" \t") + 1);
    if (key == "model name" || key == "Hardware" || key == "cpu model" || key == "Model") {
      const auto v = line.find_first_not_of(" \t", colon + 1);
      if (v != std::string::npos) {
        m.cpu = line.substr(v);
        if (key == "model name") break;
      }
    }
  }
  struct utsname u;
  if (::uname(&u) == 0) m.system = std::string(u.sysname) + " " + u.release + " " + u.machine;
  return m;
}

std::string now_text() {
  char written[64] = {};
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::localtime_r(&now, &tm);
  std::strftime(written, sizeof written, "%Y-%m-%d %H:%M:%S %Z", &tm);
  return written;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> domain_facts(const nlohmann::json& summary) {
  std::vector<std::pair<std::string, std::string>> facts;
  if (summary.contains("foreign_writers") && summary["foreign_writers"].is_object()) {
    const auto& fw = summary["foreign_writers"];
    const std::string policy = fw.value("policy", "");
    std::string line;
    if (fw.contains("writers") && fw["writers"].is_array()) {
      for (const auto& w : fw["writers"]) {
        if (!line.empty()) line += "; ";
        const auto samples = w.value("samples_dropped", std::uint64_t{0});
        line += "the " + w.value("node", std::string("?")) + " saw participant " + w.value("writer", std::string("?")) +
                " on " + w.value("topic", std::string("?")) + " (not the " + w.value("expected", std::string("?")) +
                "'s; " + (samples ? std::to_string(samples) + " samples dropped" : std::string("matched, wrote nothing")) +
                ", first in trial " + std::to_string(w.value("first_seen_trial", 0)) + ")";
      }
    }
    facts.emplace_back("foreign writers", (line.empty() ? std::string("none") : line) + " (dds.foreign_writers: " +
                                              policy + "; an open domain trusts every participant: SECURITY.md)");
  }
  if (summary.contains("dropped_samples") && summary["dropped_samples"].is_object()) {
    const auto& d = summary["dropped_samples"];
    std::string line;
    if (d.contains("by_node") && d["by_node"].is_object()) {
      for (const auto& [node, n] : d["by_node"].items()) {
        line += (line.empty() ? "" : ", ") + node + " " + std::to_string(n.get<std::uint64_t>());
      }
    }
    std::string above;
    if (d.contains("above_threshold") && d["above_threshold"].is_array()) {
      for (const auto& n : d["above_threshold"]) above += (above.empty() ? "" : ", ") + n.get<std::string>();
    }
    if (!above.empty()) line += "; above dds.dropped_samples_warn (" + std::to_string(d.value("warn_above", 0)) + "): " + above;
    facts.emplace_back("dropped samples", line.empty() ? "none" : line);
  }
  return facts;
}

namespace {

// The facts table: what the run was, where and when.
std::vector<std::pair<std::string, std::string>> facts_of(const RunData& run, bool config_as_run) {
  std::vector<std::pair<std::string, std::string>> facts;  // label, value (plain text)
  facts.emplace_back("experiment", run.experiment.empty() ? "unknown" : run.experiment);
  if (!run.status.empty()) facts.emplace_back("status", run.status);
  facts.emplace_back("config", (run.config_file.empty() ? std::string("unknown") : run.config_file) +
                                   (config_as_run ? " (as run: config.yaml)" : ""));
  facts.emplace_back("mode", run.mode.empty() ? "unknown" : run.mode);
  facts.emplace_back("timing", run.timing.empty() ? "unknown" : run.timing);
  facts.emplace_back("trials", std::to_string(run.trials.size()) +
                                   (run.trials_planned >= 0 ? " of " + std::to_string(run.trials_planned) + " planned" : ""));
  const double h = run.sample_time_s;
  if (h > 0) {
    facts.emplace_back("sampling", format("%g", h * 1e3) + " ms (" + format("%g", 1.0 / h) + " Hz), " +
                                       std::to_string(run.samples_per_trial) + " samples per trial");
  }
  if (run.wall_time_s >= 0) {
    std::string w = format("%.3f", run.wall_time_s) + " s";
    double per = 0;
    int known = 0;
    for (const auto& r : run.trials) {
      if (r.wall_s >= 0) {
        per += r.wall_s;
        ++known;
      }
    }
    if (known) w += ", " + format("%.3f", per / known) + " s per trial on average";
    facts.emplace_back("wall time", w);
  }
  for (auto& f : domain_facts(run.summary)) facts.push_back(std::move(f));
  facts.emplace_back("machine", machine_description());
  facts.emplace_back("report written", now_text());
  return facts;
}

// The per-trial table, with a wall time column when timing.csv gave any.
void trial_table(const RunData& run, const std::string& u, ReportView& v) {
  const std::string eu = u.empty() ? "" : " (" + u + ")";
  const bool has_wall = std::any_of(run.trials.begin(), run.trials.end(), [](const TrialRow& r) { return r.wall_s >= 0; });
  v.trial_head = {"trial", "e_max" + eu, "e_rms" + eu, "lag (trials)", "held actuations"};
  if (has_wall) v.trial_head.push_back("wall time (s)");
  if (run.has_rollouts) v.trial_head.push_back("rollout");  // a law with probe rollouts
  for (const auto& r : run.trials) {
    std::vector<std::string> row{std::to_string(r.trial), format("%.6g", r.e_max), format("%.6g", r.e_rms),
                                 std::to_string(r.lag), std::to_string(r.held)};
    if (has_wall) row.push_back(r.wall_s >= 0 ? format("%.3f", r.wall_s) : "");
    if (run.has_rollouts) row.push_back(r.rollout);
    v.trial_rows.push_back(row);
  }
}

std::vector<std::vector<std::string>> thesis_rows(const std::vector<ThesisRow>& figures) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& f : figures) {
    const std::string fu = f.unit.empty() ? "" : " " + pretty_unit(f.unit);
    std::string diff = "n/a (thesis 0)";
    if (f.thesis != 0.0 && std::isfinite(f.thesis) && std::isfinite(f.ours)) {
      diff = format("%+.2f %%", (f.ours - f.thesis) / std::abs(f.thesis) * 100.0);
    }
    rows.push_back({f.label, format("%.6g", f.thesis) + fu, format("%.6g", f.ours) + fu, diff, f.verdict, f.note});
  }
  return rows;
}

ReportView compose(const RunData& run, const ReportInputs& in, const FigurePlan& plan, const Drawing& drawing) {
  ReportView v;
  const std::string u = pretty_unit(run.unit);
  v.title = run.experiment.empty() ? run.dir : run.experiment;
  v.config_as_run = run.has_file("config.yaml");
  v.config_file = run.config_file.empty() ? "unknown" : run.config_file;
  v.facts = facts_of(run, v.config_as_run);
  v.convergence = in.convergence;
  v.thesis_rows = thesis_rows(in.thesis_figures);
  trial_table(run, u, v);
  v.unit_note = run.unit == "1" ? "Errors in the plant's own output unit." : u.empty() ? "" : "Errors in " + u + ".";
  v.final_estimates = plan.final_estimates;
  v.has_figures = !plan.figures.empty();
  v.gnuplot_missing = drawing.gnuplot_missing;
  v.no_plots = plan.figures.empty()                           ? "No plots: the directory has no trial data."
               : drawing.gnuplot_missing                      ? "No plots: gnuplot was not found (Debian: `apt-get install gnuplot-nox`)."
               : drawing.drawn.size() < plan.figures.size()   ? "Some plots could not be drawn (see the warnings on stderr)."
                                                              : "";
  for (const Figure* f : drawing.drawn) {
    v.plots.push_back({f->name, f->caption, f->note, f->width, read_text_file(run.dir + "/" + f->name + ".svg")});
  }
  return v;
}

}  // namespace

std::string machine_description() {
  const Machine m = machine();
  return m.host + ", " + std::to_string(m.cpus) + " CPUs (nproc), " + m.cpu + (m.system.empty() ? "" : ", " + m.system);
}

ReportStatus write_report(const std::string& dir, const ReportInputs& in) {
  ReportStatus st;
  auto warn = [&](const std::string& w) {
    st.warnings.push_back(w);
    if (in.log_warnings) log::warn("{}", w);
  };
  try {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      warn("report: no results directory " + dir);
      return st;
    }
    // What the run was: summary.json, unless the caller says otherwise.
    RunData run = read_run(dir);
    if (!run.summary_error.empty()) warn("report: unreadable summary.json: " + run.summary_error);
    for (auto [given, field] : {std::pair{&in.experiment, &run.experiment}, {&in.config_file, &run.config_file},
                                {&in.mode, &run.mode}, {&in.timing, &run.timing}, {&in.unit, &run.unit}}) {
      if (!given->empty()) *field = *given;
    }
    const FigurePlan plan = plan_figures(run, in.plots);
    const Drawing drawing = draw_figures(dir, plan.figures, in.gnuplot_executable, warn);
    st.plots = drawing.files;
    st.plotted = drawing.all_drawn;
    const ReportView view = compose(run, in, plan, drawing);
    write_file_atomically(dir + "/report.md", render_markdown(view));
    write_file_atomically(dir + "/report.html", render_html(view));
    st.written = true;
  } catch (const std::exception& e) {
    warn(std::string("report not written: ") + e.what());
  } catch (...) {
    warn("report not written");
  }
  return st;
}

}  // namespace iterum::supervisor
