#include "reproduce.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "core/config.hpp"
#include "core/child_process.hpp"
#include "core/log.hpp"
#include "supervisor/report.hpp"
#include "supervisor/reproduction.hpp"
#include "supervisor/results.hpp"

namespace iterum::apps {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {
// Runs args with stdout+stderr to log; returns the wait status, or -1 when interrupted.
int run_logged(const std::vector<std::string>& args, const std::string& log, const std::atomic<bool>& stop) {
  std::error_code ec;
  std::filesystem::remove(log, ec);  // a fresh log per run
  child_process::ChildOptions o;
  o.stdout_to = child_process::Output::kAppendToFile;
  o.stderr_to = child_process::Output::kAppendToFile;
  o.output_file = log;
  o.die_with_parent = true;  // no experiment outlives reproduce
  child_process::Child child = child_process::spawn(args, o);
  if (!child.started()) {
    if (std::FILE* f = std::fopen(log.c_str(), "a")) {
      std::fprintf(f, "%s\n", log::format_line(log::Level::kError, child.error()).c_str());
      std::fclose(f);
    }
    return 127 << 8;  // as a shell reports a command it cannot run
  }
  for (;;) {
    if (const auto st = child.wait_for(0.05)) return *st;
    if (stop.load()) {
      child.signal(SIGINT);
      child.wait();
      return -1;
    }
  }
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream b;
  b << in.rdbuf();
  return b.str();
}
}  // namespace

int reproduce(const ReproduceOptions& opt, const std::atomic<bool>& stop) {
  // Every config with a thesis section, validated before anything runs.
  std::vector<std::pair<std::string, config::ExperimentConfig>> runs;
  std::error_code ec;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(opt.configs_dir, ec)) {
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  }
  if (ec) {
    log::error("{}: {}", opt.configs_dir, ec.message());
    return 2;
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    try {
      auto cfg = config::load_config(f.string());
      if (cfg.thesis.chapter > 0) runs.emplace_back(f.string(), std::move(cfg));
    } catch (const config::ConfigError& e) {
      log::error("{}", e.what());
      return 2;
    }
  }
  if (runs.empty()) {
    log::error("{}: no config has a thesis: section", opt.configs_dir);
    return 2;
  }
  fs::create_directories(opt.out_root, ec);
  if (ec) {
    log::error("cannot create {}: {}", opt.out_root, ec.message());
    return 1;
  }
  // Into the results folder unless asked: the tracked REPRODUCTION.md changes only on purpose.
  const std::string write_file =
      opt.write_file.empty() ? (fs::path(opt.out_root) / "REPRODUCTION.md").string() : opt.write_file;
  std::printf("iterum reproduce: %zu experiments (%s) -> %s\n", runs.size(), opt.mode.c_str(), opt.out_root.c_str());
  std::fflush(stdout);

  const auto t0 = Clock::now();
  std::vector<supervisor::ExperimentOutcome> outcomes;
  int failed = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& [file, cfg] = runs[i];
    supervisor::ExperimentOutcome o;
    o.config_file = file;
    o.name = cfg.name;
    o.thesis = cfg.thesis;
    o.results_dir = (fs::path(opt.out_root) / cfg.name).string();
    const auto t = Clock::now();
    std::vector<std::string> args{opt.executable, "run", file, "--mode", opt.mode, "--out", o.results_dir,
                                  "--allow-divergent", "--log-level", opt.log_level};
    if (opt.domain >= 0) args.insert(args.end(), {"--domain", std::to_string(opt.domain)});
    const int st = run_logged(args, o.results_dir + ".log", stop);
    if (st < 0) {
      log::warn("reproduce: interrupted; {} not written", write_file);
      return 130;
    }
    o.exit_status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    o.wall_time_s = std::chrono::duration<double>(Clock::now() - t).count();
    outcomes.push_back(std::move(o));
    if (outcomes.back().exit_status != 0) ++failed;
    std::printf("[%2zu/%zu] %-28s %6.1f s  %s\n", i + 1, runs.size(), cfg.name.c_str(), outcomes.back().wall_time_s,
                outcomes.back().exit_status == 0 ? "ok"
                                                 : ("FAILED (exit " + std::to_string(outcomes.back().exit_status) +
                                                    ", see " + outcomes.back().results_dir + ".log)")
                                                       .c_str());
    std::fflush(stdout);
  }
  // Figures after every run: a figure may read a sibling experiment's results.
  std::map<std::string, int> tally;
  for (auto& o : outcomes) {
    o.figures = supervisor::evaluate_thesis_figures(o.results_dir, o.thesis);
    for (const auto& f : o.figures) ++tally[f.verdict];
    // The run's own report gets the cross-experiment figures too.
    const auto& cfg = runs[static_cast<std::size_t>(&o - outcomes.data())].second;
    supervisor::ReportInputs in = supervisor::report_inputs(o.results_dir, o.thesis, &cfg);
    in.log_warnings = false;
    supervisor::write_report(o.results_dir, in);
  }
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();
  const fs::path target = fs::absolute(write_file);
  const std::string link_base =
      fs::relative(fs::absolute(opt.out_root), target.parent_path(), ec).string();
  const std::string md = supervisor::reproduction_markdown(
      outcomes, "iterum reproduce --mode " + opt.mode, supervisor::machine_description(), total,
      opt.notes_file.empty() ? "" : read_file(opt.notes_file), ec ? opt.out_root : link_base);
  supervisor::write_file_atomically(target.string(), md);
  std::printf("iterum reproduce: %.0f s; wrote %s:", total, write_file.c_str());
  for (const auto& [v, n] : tally) std::printf(" %d %s,", n, v.c_str());
  std::printf(" %d run(s) failed\n", failed);
  return failed ? 1 : 0;
}

}  // namespace iterum::apps
