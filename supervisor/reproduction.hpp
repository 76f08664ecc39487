// Thesis vs ours: reads the figures a config's thesis: section names from a results
// directory and gives each a verdict; writes REPRODUCTION.md from a set of runs.
#pragma once

#include <string>
#include <vector>

#include "core/config.hpp"
#include "supervisor/report.hpp"

namespace iterum::supervisor {

struct FigureOutcome {
  config::ThesisFigure figure;
  bool available = false;  // ours could be read from the results
  double ours = 0.0;
  double difference = 0.0;  // (ours - thesis) / |thesis|; absolute when the thesis gives 0
  std::string verdict;      // reproduced, close, not reproduced, calibrated, unavailable
  std::string missing;      // why ours is unavailable
};

// Verdict of one figure: kValue within tolerance "reproduced", within 3x "close";
// kAbove/kBelow: ours must exceed / stay under the thesis' value; kCalibrated: a config
// choice made to match it (reported, never counted as reproduced).
std::string verdict_of(const config::ThesisFigure& f, double ours, double* difference);

// Reads each figure's `ours` from results_dir (trials.csv, *.json) and from sibling
// directories named by EXPERIMENT:: prefixes.
std::vector<FigureOutcome> evaluate_thesis_figures(const std::string& results_dir, const config::ThesisConfig& t);

// The report's inputs with the thesis figures of `t` evaluated in results_dir, and the
// convergence check of cfg (when given).
ReportInputs report_inputs(const std::string& results_dir, const config::ThesisConfig& t,
                           const config::ExperimentConfig* cfg = nullptr);

struct ExperimentOutcome {
  std::string config_file;  // as given to reproduce, e.g. configs/ch3_ilc_pmlm.yaml
  std::string name;
  std::string results_dir;
  config::ThesisConfig thesis;
  int exit_status = 0;
  double wall_time_s = 0.0;
  std::vector<FigureOutcome> figures;
};

// REPRODUCTION.md: one table per chapter (figure, source, thesis, ours, difference,
// verdict, why), a tally, links to each run's report and plots, then `notes_markdown`
// (the analysis that explains the verdicts).
std::string reproduction_markdown(const std::vector<ExperimentOutcome>& runs, const std::string& command,
                                  const std::string& machine, double total_wall_s, const std::string& notes_markdown,
                                  const std::string& link_base);

}  // namespace iterum::supervisor
