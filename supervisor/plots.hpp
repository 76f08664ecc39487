// The report's plots: which figures a run's data allows (gnuplot commands for each), the
// script report.gp that draws them all, and gnuplot run on it once per figure (PNG and
// SVG). gnuplot is run directly, never through a shell, with a timeout.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "supervisor/run_reader.hpp"

namespace iterum::config {
struct ExperimentConfig;
}

namespace iterum::supervisor {

// The convergence condition's curve a run writes (convergence.hpp: write_convergence_condition).
inline constexpr const char* kConvergenceConditionCsv = "convergence_condition.csv";

// The ripple spectrum an identify_ripple run writes (identification.cpp), and its peaks.
inline constexpr const char* kRippleSpectrumCsv = "ripple_spectrum.csv";
inline constexpr const char* kIdentificationJson = "identification.json";
// The learned signal over trials, trial x time (thinned), written with the plots for learned_map.
inline constexpr const char* kLearnedMapCsv = "learned_map.csv";

struct Figure {
  std::string name;      // file stem, and the script's `fig` value
  std::string caption;   // for the report
  std::string body;      // gnuplot commands drawing it (terminal and output already set)
  int width = 900, height = 500;
  std::string note;      // shown under the plot in the report
  std::string data;      // gnuplot data blocks the body reads ($name << EOD ... EOD), put
                         // at the script's top level (gnuplot refuses them inside a block)
  // Files the commands read that the run did not write (name, contents): written beside
  // report.gp before gnuplot runs.
  std::vector<std::pair<std::string, std::string>> data_files = {};
};

// What the plots need of the run's config; the report's caller fills it (plot_config) when
// the config loads. Unknown (known = false): the plots go by the data alone.
struct PlotConfig {
  bool known = false;
  bool learns = true;        // learning.law is not none
  bool lti = false;          // plant.type lti: the input is in the plant's own unit, not volts
  double input_max = 0;      // plant.limits.input_max; 0: none configured
  double force_max_N = 0;    // plant.limits.force_N; 0: none configured
  bool tune_pid = false;     // task tune_pid
  int learning_trials = 0;   // tune_pid: tuning.ilc_trials; the trials after them validate
};

PlotConfig plot_config(const config::ExperimentConfig& cfg);

struct FigurePlan {
  std::vector<Figure> figures;  // in the report's order
  // The online estimates' final values (name, value with unit), read with Figure 2.11's
  // plot: those of summary.json's final_estimates that the estimates file has.
  std::vector<std::pair<std::string, std::string>> final_estimates;
};

// The figures `run`'s data allows: convergence (learning and validation trials apart for a
// tune_pid run), tracking error of the first, middle and last trials, each on its own scale
// and overlaid on one (error_overlay), reference and output (tracking), the control input
// against the plant's limits (input), the parts of the last trial's control, the learned
// signal over trials (learned_map), the online estimates (Figure 2.11), the PID tuner's step
// responses (Figure 4.10) and the ripple spectrum of an identify_ripple run (spectrum).
// run.experiment titles them and run.unit labels their axes.
FigurePlan plan_figures(const RunData& run, const PlotConfig& cfg = {});

// report.gp: every figure, one `if (fig eq ...)` block each; `gnuplot report.gp` in the
// results directory redraws them all.
std::string gnuplot_script(const std::vector<Figure>& figures);

struct Drawing {
  bool gnuplot_missing = false;       // the executable was not found: nothing drawn
  bool all_drawn = false;             // gnuplot ran and drew every figure
  std::vector<const Figure*> drawn;   // those drawn (both files on disk)
  std::vector<std::string> files;     // NAME.png, NAME.svg of each drawn figure
};

// Writes dir/report.gp and draws each figure with `gnuplot_executable` (a name looked up
// on PATH, or a path) into dir/NAME.png and NAME.svg, each written whole. Every problem is
// one line given to `warn`; never throws for a gnuplot failure.
Drawing draw_figures(const std::string& dir, const std::vector<Figure>& figures, const std::string& gnuplot_executable,
                     const std::function<void(const std::string&)>& warn);

// "b_m_per_V_s2" (an estimates_NNN.csv column) -> {"b", "m/(V s²)"}.
std::pair<std::string, std::string> estimate_name_unit(const std::string& column);

}  // namespace iterum::supervisor
