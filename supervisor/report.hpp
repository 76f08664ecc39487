// The per-run report: plots (gnuplot, PNG and SVG) and report.md / report.html, written
// into a finished (or interrupted) results directory from the files already in it. The
// run is read by run_reader.hpp, the plots planned and drawn by plots.hpp, the text
// rendered by render.hpp; this file decides what the report says.
//
// Plots need gnuplot on the machine (Debian: gnuplot-nox). Without it the report is
// written without plots and one warning line says so: a report never fails a run.
#pragma once

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "supervisor/plots.hpp"

namespace iterum::supervisor {

// One row of the report's thesis-vs-ours table, e.g. {"e_max, trial 20", 1.5, 1.5066, "um"}.
struct ThesisRow {
  std::string label;
  double thesis = 0.0;
  double ours = 0.0;
  std::string unit;     // shown as is; optional
  std::string verdict;  // reproduction.hpp's verdict_of; optional
  std::string note;     // why ours differs; optional
};

// This machine in one line: host, CPUs (nproc), CPU model, kernel.
std::string machine_description();

struct ReportInputs {
  // Each empty field is taken from the directory's summary.json (the unit, failing that,
  // from trial_NNN.csv's header).
  std::string experiment;
  std::string config_file;
  std::string mode;    // "distributed", "inprocess"
  std::string timing;  // "lockstep", "realtime"
  std::string unit;    // "um", "mm", "m" or "1"
  std::vector<ThesisRow> thesis_figures;
  std::vector<std::string> convergence;  // the convergence check's figures and verdict, a line each
  PlotConfig plots;  // the config's part in the plots (limits, tune_pid's trials); unknown: from the data alone
  // A name looked up on PATH, or a path. Never passed to a shell.
  std::string gnuplot_executable = "gnuplot";
  bool log_warnings = true;  // each warning a line of the log (core/log); false: only in ReportStatus
};

struct ReportStatus {
  bool written = false;               // report.md and report.html are on disk
  bool plotted = false;               // gnuplot ran and produced every plot it was asked for
  std::vector<std::string> plots;     // plot files written, relative to the results directory
  std::vector<std::string> warnings;  // also logged, one line each, unless ReportInputs::log_warnings is false
};

// The report's lines on the DDS domain from a summary.json (distributed runs): the foreign
// writers the nodes saw ("none" too) and the samples each node dropped. Empty without them.
std::vector<std::pair<std::string, std::string>> domain_facts(const nlohmann::json& summary);

// Writes into `results_dir`: report.gp (the gnuplot script; `cd DIR && gnuplot report.gp`
// redraws every plot), convergence / tracking_error / learned_signals / estimates .png and
// .svg (those the data allows), report.md (links the PNGs) and report.html (the SVGs
// inline, stands alone).
// Every file is written whole (temporary name, then rename). Never throws: a problem is a
// warning in the returned status.
ReportStatus write_report(const std::string& results_dir, const ReportInputs& in = {});

}  // namespace iterum::supervisor
