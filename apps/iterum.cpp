// iterum: the command line. The only code that knows every role.
#include "iterum_version.hpp"  // generated (cmake/version.cmake)
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <optional>
#include <random>
#include <string>

#include "core/config.hpp"
#include "core/log.hpp"
#include "components/launcher.hpp"
#include "components/monitor.hpp"
#include "components/web_monitor.hpp"
#include "components/nodes.hpp"
#include "components/plant_parts.hpp"
#include "reproduce.hpp"
#include "supervisor/plots.hpp"
#include "supervisor/report.hpp"
#include "supervisor/run_reader.hpp"
#include "supervisor/reproduction.hpp"
#include "supervisor/convergence.hpp"
#include "supervisor/inprocess.hpp"
#include "supervisor/learn_series.hpp"

namespace {
std::atomic<bool> g_stop{false};

// Prints the convergence figures and the verdict of cfg's learning law; returns whether
// the config may run as it is ("" from refusal(): monotonic, or accepted asymptotic).
bool print_convergence(const iterum::config::ExperimentConfig& cfg, std::FILE* out) {
  using iterum::supervisor::Verdict;
  const auto r = iterum::supervisor::check_convergence(cfg);
  if (!r.applies) return true;
  for (const auto& f : r.figures) std::fprintf(out, "  %-48s %.7g  (%s)\n", f.name.c_str(), f.value, f.meaning.c_str());
  for (const auto& w : r.warnings) std::fprintf(out, "  warning: %s\n", w.c_str());
  switch (r.verdict) {
    case Verdict::kMonotonic:
      std::fprintf(out, "  verdict: monotonic (contracts by %.4g per trial, margin %.3g)\n", r.monotonic_factor,
                   1.0 - r.monotonic_factor);
      break;
    case Verdict::kAsymptotic:
      if (r.growth_band_high_rad_s > 0) {
        std::fprintf(out, "  verdict: asymptotic only (converges in the end; over %d trials the error may grow by up to %.3g, "
                     "%.0f-%.0f rad/s)\n", cfg.trials, r.worst_growth, r.growth_band_low_rad_s, r.growth_band_high_rad_s);
      } else {  // no band predicted to grow (the model-free law: its margin is not trusted)
        std::fprintf(out, "  verdict: asymptotic only (converges in the end; no growth predicted on the model, none guaranteed)\n");
      }
      break;
    case Verdict::kDivergent: std::fprintf(out, "  verdict: divergent (does NOT converge)\n"); break;
    case Verdict::kNone: std::fprintf(out, "  verdict: %s\n", r.converges ? "converges" : "does NOT converge"); break;
  }
  if (!r.suggestion.empty() && r.verdict != Verdict::kMonotonic) std::fprintf(out, "  suggestion: %s\n", r.suggestion.c_str());
  const std::string why = iterum::supervisor::refusal(r, cfg);
  if (!why.empty()) std::fprintf(out, "  refused: %s\n", why.c_str());
  return why.empty();
}
// iterum check --plot DIR: the law's condition against frequency, as the run's report draws it.
bool plot_convergence(const iterum::config::ExperimentConfig& cfg, const std::string& dir) {
  namespace sv = iterum::supervisor;
  const auto r = sv::check_convergence(cfg);
  if (r.curve.empty()) {
    iterum::log::error("this learning law has no frequency-domain condition to plot");
    return false;
  }
  std::filesystem::create_directories(dir);
  sv::write_convergence_condition(dir, r);
  sv::RunData run = sv::read_run(dir);
  run.experiment = cfg.name;
  std::vector<sv::Figure> figs;
  for (auto& f : sv::plan_figures(run).figures) {
    if (f.name == "convergence_condition") figs.push_back(f);
  }
  const auto d = sv::draw_figures(dir, figs, "gnuplot", [](const std::string& w) { iterum::log::warn("{}", w); });
  std::printf("  plot: %s/convergence_condition.csv%s\n", dir.c_str(), d.all_drawn ? " (.png, .svg)" : "");
  return true;
}

// The convergence figures and verdict as print_convergence() prints them, for the log.
std::string convergence_text(const iterum::config::ExperimentConfig& cfg) {
  char* buf = nullptr;
  std::size_t n = 0;
  std::FILE* f = ::open_memstream(&buf, &n);
  if (!f) return "";
  print_convergence(cfg, f);
  std::fclose(f);
  std::string text(buf, n);
  std::free(buf);
  return text;
}

extern "C" void on_signal(int) { g_stop.store(true); }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// results/<date>-<time>-<name>, never an existing directory.
std::string default_out_dir(const std::string& name) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::string base = std::string("results/") + stamp + "-" + name;
  std::string dir = base;
  for (int i = 2; std::filesystem::exists(dir); ++i) dir = base + "-" + std::to_string(i);
  return dir;
}

std::string self_exe() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("iterum") : p.string();
}

struct Common {
  std::vector<std::string> sets;
  int domain = -1;
};

// --verbose and --log-level, on every command: one of them parses (commands are exclusive).
struct LogArgs {
  bool verbose = false;
  std::string level;  // "": not given
  iterum::log::Level effective() const {
    if (!level.empty()) return *iterum::log::parse_level(level);  // checked by the validator
    return verbose ? iterum::log::Level::kDebug : iterum::log::Level::kInfo;
  }
};

void add_log_options(CLI::App* app, LogArgs& l, const char* verbose_help = "debug lines too (--log-level debug)") {
  app->add_flag("--verbose,-v", l.verbose, verbose_help);
  app->add_option("--log-level", l.level,
                  "trace, debug, info, warn, error or off: the lowest level logged on stderr (default info; "
                  "--verbose: debug); iterum run passes it to the nodes")
      ->check(CLI::Validator(
          [](std::string& v) { return iterum::log::parse_level(v) ? std::string() : iterum::log::level_error(v); },
          "LEVEL"));
}

void add_common(CLI::App* app, Common& c) {
  app->add_option("--set", c.sets, "override a config value, e.g. --set learning.gain=0.1 (repeatable)");
  app->add_option("--domain", c.domain, "DDS domain id (overrides dds.domain_id)")->check(CLI::Range(0, 232));
}

iterum::config::ExperimentConfig load(const std::string& file, const Common& c) {
  auto sets = c.sets;
  if (c.domain >= 0) sets.push_back("dds.domain_id=" + std::to_string(c.domain));
  return iterum::config::load_config(file, iterum::config::parse_overrides(sets));
}

std::vector<std::string> forwarded_args(const Common& c) {
  std::vector<std::string> out;
  for (const auto& s : c.sets) {
    out.push_back("--set");
    out.push_back(s);
  }
  if (c.domain >= 0) {
    out.push_back("--domain");
    out.push_back(std::to_string(c.domain));
  }
  return out;
}

// iterum run / identify / tune: one experiment, in process or as three nodes over DDS.
struct RunCommand {
  std::string file, out, mode;
  bool verbose = false, allow_divergent = false;
  const char* task = nullptr;  // identify/tune: the task the config must have
  iterum::log::Level log_level = iterum::log::Level::kInfo;  // the nodes' too
};

int run_command(const RunCommand& c, const Common& common) {
  const auto cfg = load(c.file, common);  // validated before anything is created
  const char* needed = c.task && std::string(c.task) == "identify_ripple" && cfg.task != iterum::config::Task::kIdentifyRipple
                           ? "identify_ripple"
                       : c.task && std::string(c.task) == "tune_pid" && cfg.task != iterum::config::Task::kTunePid
                           ? "tune_pid"
                           : nullptr;
  if (needed) {
    iterum::log::error("{}: experiment.task: this command needs task: {}", c.file, needed);
    return iterum::nodes::kExitUsage;
  }
  if (cfg.plant.external && c.mode == "inprocess") {
    iterum::log::error("{}: plant.type: external: the plant is a drive node of its own (docs/PLANT-PROTOCOL.md); "
                       "it runs only distributed", c.file);
    return iterum::nodes::kExitUsage;
  }
  if (!c.allow_divergent && !iterum::supervisor::refusal(iterum::supervisor::check_convergence(cfg), cfg).empty()) {
    iterum::log::error("{}: the learning law's convergence condition fails:", c.file);
    iterum::log::write(iterum::log::Level::kError, convergence_text(cfg));
    iterum::log::error("refusing to run (--allow-divergent runs it anyway)");
    return iterum::nodes::kExitUsage;
  }
  const std::string out = c.out.empty() ? default_out_dir(cfg.name) : c.out;
  std::printf("iterum: %s, %d trials, %s, %s -> %s\n", cfg.name.c_str(), cfg.trials, c.mode.c_str(),
              iterum::config::timing_name(cfg.timing), out.c_str());
  std::fflush(stdout);
  int rc = 0;
  if (c.mode == "inprocess") {
    rc = iterum::supervisor::run_inprocess(cfg, out, g_stop, c.verbose);
  } else {
    iterum::launcher::LaunchOptions opt;
    opt.executable = self_exe();
    opt.config_path = c.file;
    opt.node_args = forwarded_args(common);
    opt.node_args.insert(opt.node_args.end(), {"--log-level", iterum::log::level_name(c.log_level)});
    opt.out_dir = out;
    std::random_device rd;
    opt.run_id = (static_cast<std::uint64_t>(rd()) << 32 | rd()) | 1;
    opt.stop = &g_stop;
    opt.config = &cfg;
    opt.verbose = c.verbose;
    rc = iterum::launcher::launch_local(opt);
  }
  if (rc == 0) std::printf("iterum: done; results in %s (report: %s/report.md)\n", out.c_str(), out.c_str());
  return rc;
}

// iterum learn: one step of a series whose trials run on a target without DDS (README,
// "Learning from recorded trials").
int learn_command(const std::string& file, const Common& common, const iterum::supervisor::LearnStep& step,
                  bool allow_divergent) {
  namespace sv = iterum::supervisor;
  const auto cfg = load(file, common);
  if (step.init && !allow_divergent && !sv::refusal(sv::check_convergence(cfg), cfg).empty()) {
    iterum::log::error("{}: the learning law's convergence condition fails:", file);
    iterum::log::write(iterum::log::Level::kError, convergence_text(cfg));
    iterum::log::error("refusing to start the series (--allow-divergent starts it anyway)");
    return iterum::nodes::kExitUsage;
  }
  const sv::LearnReport r = sv::learn_step(cfg, step);
  const char* unit = cfg.output.unit == "1" ? "" : cfg.output.unit.c_str();
  if (step.init) {
    std::printf("iterum learn: %s: a series of %d trials of %d samples (h = %g s) in %s\n", cfg.name.c_str(), cfg.trials,
                cfg.samples_per_trial(), cfg.sample_time_s, step.state_dir.c_str());
  } else {
    std::printf("iterum learn: %s: trial %d/%d  e_max = %.6g %s  e_rms = %.6g %s", cfg.name.c_str(), r.recorded,
                cfg.trials, r.figures.metrics.e_max, unit, r.figures.metrics.e_rms, unit);
    if (r.recorded > 1) std::printf("  (%.3g of trial 1's e_rms)", r.figures.metrics.e_rms / r.first_e_rms);
    std::printf("\n");
  }
  for (const auto& n : r.notes) std::printf("iterum learn: %s\n", n.c_str());
  if (!r.not_learned.empty()) {
    std::printf("iterum learn: trial %d not learned from (%s): the last good update again\n", r.recorded,
                r.not_learned.c_str());
  }
  if (r.next_trial == 0) {
    std::printf("iterum learn: the series is complete (%d trials); %s/state holds every record\n", cfg.trials,
                step.state_dir.c_str());
  } else {
    std::printf("iterum learn: trial %d's update%s -> %s\n", r.next_trial,
                r.next_rollout.empty() ? "" : (" (" + r.next_rollout + " rollout)").c_str(), r.out_path.c_str());
  }
  return 0;
}

// iterum report DIR: report.md, report.html and the plots again from a results directory.
int report_command(const std::string& report_dir) {
  const std::string cfg_file = report_dir + "/config.yaml";
  iterum::config::ThesisConfig thesis;
  std::optional<iterum::config::ExperimentConfig> as_run;  // for the convergence check, when it still loads
  if (std::filesystem::exists(cfg_file)) {
    thesis = iterum::config::load_thesis_section(cfg_file);
    try {
      as_run = iterum::config::load_config(cfg_file);
    } catch (const iterum::config::ConfigError&) {
    }
  }
  const auto st = iterum::supervisor::write_report(
      report_dir, iterum::supervisor::report_inputs(report_dir, thesis, as_run ? &*as_run : nullptr));
  if (!st.written) return iterum::nodes::kExitFailure;
  std::printf("iterum: wrote %s/report.md and report.html (%zu plots)\n", report_dir.c_str(), st.plots.size());
  return 0;
}

struct WebMonitorArgs {
  bool web = false;
  std::string bind = "127.0.0.1";
  int port = 8080;
};

// iterum monitor: the nodes of a domain, from their status topic (--web: as a live page).
int monitor_command(const std::string& file, const Common& common, double duration_s, bool once,
                    const WebMonitorArgs& web) {
  iterum::config::DdsConfig dds;
  iterum::monitor::WebOptions wo;
  if (!file.empty()) {
    const auto cfg = load(file, common);
    dds = cfg.dds;
    wo.sample_time_s = cfg.sample_time_s;  // e(t) against time, in the config's output unit
    wo.unit = cfg.output.unit;
  } else {
    for (const auto& [k, v] : iterum::config::parse_overrides(common.sets)) {
      throw iterum::config::ConfigError("--set " + k + "=" + v + ": monitor takes --set only with --config");
    }
  }
  if (common.domain >= 0) dds.domain_id = common.domain;
  if (web.web) {
    wo.bind = web.bind;
    wo.port = web.port;
    wo.duration_s = duration_s;
    return iterum::monitor::run_web_monitor(dds, wo, g_stop);
  }
  iterum::monitor::MonitorOptions mo;
  mo.duration_s = duration_s;
  mo.once = once;
  return iterum::monitor::run_monitor(dds, mo, g_stop);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Iterum: learning motion control over DDS (plant, controller and learning supervisor)"};
  app.set_version_flag("--version", std::string("iterum ") + ITERUM_VERSION + " (git " + ITERUM_GIT_REVISION + ")");
  app.require_subcommand(1);

  LogArgs log_args;  // every command's
  Common run_common;
  std::string run_file, run_out, run_mode = "distributed";
  // run, identify and tune take the same options; identify and tune also demand the task.
  auto experiment_command = [&](const char* name, const char* what) {
    auto* sub = app.add_subcommand(name, what);
    sub->add_option("config", run_file, "experiment config (YAML)")->required();
    sub->add_option("--out", run_out, "results directory (default results/<date>-<time>-<name>, never an existing one)");
    sub->add_option("--mode", run_mode, "distributed: three processes over DDS; inprocess: one process, no DDS")
        ->check(CLI::IsMember({"distributed", "inprocess"}))
        ->capture_default_str();
    add_log_options(sub, log_args,
                    "node output on the terminal instead of <out>/logs/*.log and the progress line, with debug lines "
                    "(--log-level debug)");
    add_common(sub, run_common);
    return sub;
  };
  auto* run = experiment_command("run", "run an experiment (distributed over DDS on localhost by default)");
  bool allow_divergent = false;
  run->add_flag("--allow-divergent", allow_divergent, "run even when the learning law's convergence condition fails");
  auto* identify = experiment_command("identify", "run a ripple identification (task: identify_ripple, section 2.3)");
  auto* tune = experiment_command("tune", "run a PID auto-tuning (task: tune_pid, chapter 4's three phases)");

  Common node_common;
  std::string node_role, node_file, node_out, node_axis;
  std::uint64_t node_run_id = 0;
  auto* node = app.add_subcommand("node", "run one node of a distributed experiment");
  node->add_option("role", node_role, "plant, controller or supervisor")
      ->required()
      ->check(CLI::IsMember({"plant", "controller", "supervisor"}));
  node->add_option("--config", node_file, "experiment config (YAML)")->required();
  node->add_option("--run-id", node_run_id, "run to join (0: the supervisor's, whichever it is)")->capture_default_str();
  node->add_option("--axis", node_axis,
                   "plant, with dds.plant_nodes: per_axis: the axis this node serves, by name (axes: name); it "
                   "simulates the whole drive and publishes its axis' measurement");
  node->add_option("--out", node_out,
                   "supervisor: results directory (default results/<date>-<time>-<name>); controller: where its "
                   "journal goes (<out>/state/controller), so that a restarted controller can resume the run");
  add_common(node, node_common);
  add_log_options(node, log_args);

  Common check_common;
  std::string check_file;
  bool check_schema = false;
  auto* check = app.add_subcommand("check", "validate a config");
  auto* check_config = check->add_option("config", check_file, "experiment config (YAML)");
  check->add_flag("--schema", check_schema, "print the reference of every config key (Markdown) instead")
      ->excludes(check_config);
  std::string check_plot_dir;
  check->add_option("--plot", check_plot_dir,
                    "write the convergence condition |Q(1 - L G)| against frequency to DIR "
                    "(convergence_condition.csv, .png, .svg)");
  add_common(check, check_common);
  add_log_options(check, log_args);

  std::string report_dir;
  auto* report = app.add_subcommand("report", "rewrite report.md, report.html and the plots of a results directory");
  report->add_option("dir", report_dir, "results directory of a run")->required()->check(CLI::ExistingDirectory);
  add_log_options(report, log_args);

  std::string repro_configs = "configs", repro_out, repro_file, repro_mode = "inprocess";
  int repro_domain = -1;
  std::string repro_notes = "docs/reproduction-notes.md";
  auto* reproduce = app.add_subcommand(
      "reproduce", "run every thesis config (those with a thesis: section) and write REPRODUCTION.md beside the results");
  reproduce->add_option("--configs", repro_configs, "directory of the configs")->capture_default_str();
  reproduce->add_option("--out", repro_out, "results root, one directory per experiment (default results/<date>-<time>-reproduce)");
  reproduce->add_option("--write", repro_file,
                        "the Markdown file to write (default: REPRODUCTION.md in the results root; the project's "
                        "tracked one: --write REPRODUCTION.md)");
  reproduce->add_option("--notes", repro_notes, "analysis appended to it")->capture_default_str();
  reproduce->add_option("--mode", repro_mode, "inprocess (bit-identical to lockstep over DDS, tested) or distributed")
      ->check(CLI::IsMember({"distributed", "inprocess"}))
      ->capture_default_str();
  reproduce->add_option("--domain", repro_domain, "DDS domain id of every run (overrides each config's dds.domain_id)")
      ->check(CLI::Range(0, 232));
  add_log_options(reproduce, log_args);

  Common learn_common;
  std::string learn_file;
  iterum::supervisor::LearnStep learn_step;
  bool learn_allow_divergent = false;
  auto* learn = app.add_subcommand(
      "learn", "learn from one trial recorded on a target without DDS and write the next trial's signals (CSV)");
  learn->add_option("config", learn_file, "experiment config (YAML): the law, and the trial's length and sample time")
      ->required();
  learn->add_option("--state", learn_step.state_dir, "the series' state directory (the law's journal)")->required();
  auto* learn_init = learn->add_flag("--init", learn_step.init, "start a series in a new or empty --state: trial 1's update");
  auto* learn_trial = learn->add_option("--trial", learn_step.recorded_trial,
                                        "the CSV of the trial the target just ran: time_s, reference_<unit>, "
                                        "output_<unit>, input_V");
  learn_init->excludes(learn_trial);
  learn->add_option("--out", learn_step.out, "where the next trial's update goes (default <state>/update_NNN.csv)");
  learn->add_flag("--allow-divergent", learn_allow_divergent,
                  "--init: start even when the learning law's convergence condition fails");
  add_common(learn, learn_common);
  add_log_options(learn, log_args);

  Common monitor_common;
  std::string monitor_file;
  double monitor_duration = 0.0;
  bool monitor_once = false;
  auto* mon = app.add_subcommand("monitor", "show live which nodes are up on a domain, from their status topic");
  mon->add_option("--config", monitor_file, "a config whose dds: section says how to reach the domain (optional)");
  mon->add_option("--duration", monitor_duration, "seconds to watch (0: until Ctrl-C)")->capture_default_str();
  auto* once_flag =
      mon->add_flag("--once", monitor_once, "print one table after 3 s of discovery and exit (1 when no node was seen)");
  WebMonitorArgs monitor_web;
  auto* web_flag = mon->add_flag("--web", monitor_web.web,
                                 "serve a live page instead (nodes, progress, e_MAX/e_RMS per trial, the latest "
                                 "trial's e(t)); with --config, e(t) against time")
                       ->excludes(once_flag);
  mon->add_option("--port", monitor_web.port, "--web: TCP port (0: any free one; the URL is printed)")
      ->check(CLI::Range(0, 65535))
      ->needs(web_flag)
      ->capture_default_str();
  mon->add_option("--bind", monitor_web.bind,
                  "--web: address to listen on (default: this machine only; 0.0.0.0 opens it to the network)")
      ->needs(web_flag)
      ->capture_default_str();
  add_common(mon, monitor_common);
  add_log_options(mon, log_args);

  try {
    app.parse(argc, argv);
    if (*check && !check_schema && check_file.empty()) throw CLI::RequiredError("config");  // one or the other
    if (*learn && !learn_step.init && learn_step.recorded_trial.empty()) throw CLI::RequiredError("--init or --trial");
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : iterum::nodes::kExitUsage;
  }
  // The role in every log line: a node's own; the launcher of a distributed run; iterum else.
  const bool launches = (*run || *identify || *tune) && run_mode == "distributed";
  // A plant node of one axis logs as its role, e.g. "plant-y2" (components/plant_parts.hpp).
  const std::string node_log_role =
      node_role == "plant" && !node_axis.empty() ? iterum::components::plant_axis_role(node_axis) : node_role;
  iterum::log::init(*node ? node_log_role : *mon ? "monitor" : launches ? "launcher" : "iterum", log_args.effective());
  install_signal_handlers();

  try {
    if (*check) {
      if (check_schema) {
        std::fputs(iterum::config::schema_reference().c_str(), stdout);
        return 0;
      }
      const auto cfg = load(check_file, check_common);
      std::printf("%s: valid (%s, %d trials of %d samples, h = %g s, %s)\n", check_file.c_str(), cfg.name.c_str(),
                  cfg.trials, cfg.samples_per_trial(), cfg.sample_time_s, iterum::config::timing_name(cfg.timing));
      const bool may_run = print_convergence(cfg, stdout);
      if (!check_plot_dir.empty() && !plot_convergence(cfg, check_plot_dir)) return iterum::nodes::kExitFailure;
      return may_run ? 0 : iterum::nodes::kExitFailure;
    }
    if (*report) return report_command(report_dir);
    if (*learn) return learn_command(learn_file, learn_common, learn_step, learn_allow_divergent);
    if (*reproduce) {
      return iterum::apps::reproduce({self_exe(), repro_configs, repro_out.empty() ? default_out_dir("reproduce") : repro_out,
                                      repro_file, repro_notes, repro_mode, repro_domain,
                                      iterum::log::level_name(log_args.effective())},
                                     g_stop);
    }
    if (*mon) return monitor_command(monitor_file, monitor_common, monitor_duration, monitor_once, monitor_web);
    if (*node) {
      const auto cfg = load(node_file, node_common);
      iterum::nodes::NodeOptions opt;
      opt.config = &cfg;
      opt.run_id = node_run_id;
      opt.stop = &g_stop;
      if (node_role == "plant" && cfg.plant.external) {
        iterum::log::error("{}: plant.type: external: the plant is your drive node (docs/PLANT-PROTOCOL.md), "
                           "not iterum node plant", node_file);
        return iterum::nodes::kExitUsage;
      }
      if (node_role == "plant") {
        const bool per_axis = cfg.dds.plant_nodes == iterum::config::PlantNodes::kPerAxis;
        if (per_axis != !node_axis.empty()) {
          iterum::log::error("{}: dds.plant_nodes is {}: {}", node_file, per_axis ? "per_axis" : "one",
                             per_axis ? "start one plant node per axis, each with --axis NAME"
                                      : "--axis is for dds.plant_nodes: per_axis");
          return iterum::nodes::kExitUsage;
        }
        for (int a = 0; per_axis && a < cfg.axes(); ++a) {
          if (cfg.axis(a).axis_name == node_axis) opt.plant_axis = a;
        }
        if (per_axis && opt.plant_axis < 0) {
          iterum::log::error("{}: --axis {}: no such axis (axes: name)", node_file, node_axis);
          return iterum::nodes::kExitUsage;
        }
        return iterum::nodes::run_plant_node(opt);
      }
      opt.out_dir = node_out;
      if (node_role == "controller") return iterum::nodes::run_controller_node(opt);
      opt.out_dir = node_out.empty() ? default_out_dir(cfg.name) : node_out;
      return iterum::nodes::run_supervisor_node(opt);
    }
    // run, identify or tune: identify and tune are runs whose config has their task
    const char* task = *identify ? "identify_ripple" : *tune ? "tune_pid" : nullptr;
    return run_command({run_file, run_out, run_mode, log_args.verbose, allow_divergent, task, log_args.effective()},
                       run_common);
  } catch (const iterum::supervisor::LearnInputError& e) {
    iterum::log::error("{}", e.what());
    return iterum::nodes::kExitUsage;
  } catch (const iterum::config::ConfigError& e) {
    iterum::log::error("{}", e.what());
    return iterum::nodes::kExitUsage;
  } catch (const std::exception& e) {
    iterum::log::error("{}", e.what());
    return iterum::nodes::kExitFailure;
  }
}
