// What the report's figure builders share (plots.cpp, plots_trials.cpp, plots_signals.cpp): gnuplot quoting,
// axis labels with units, the time axis, thinning of long trials, the trials a figure picks.
// Internal to the report's plots; plan_figures (plots.hpp) is the interface.
#pragma once

#include <string>
#include <vector>

#include "supervisor/plots.hpp"
#include "supervisor/run_reader.hpp"

namespace iterum::supervisor::plots_detail {

// A gnuplot single-quoted string: no escapes inside, '' is a quote; no control characters.
std::string gp(const std::string& s);

// "error (µm)"; the text alone when the unit is empty.
std::string with_unit(const std::string& text, const std::string& unit);

// " µm" after a number; nothing for an empty unit.
std::string unit_suffix(const std::string& unit);

// x axis over [first, last] with about `count` labelled tics at 1, 2 or 5 times a power of ten.
std::string time_axis(const CsvShape& s, int count);

// The panels' grid for n plots: one column up to two, then two columns.
void layout(int n, int& rows, int& cols);

// Trials of more samples are thinned (gnuplot `every N`) to about kThinnedPoints a curve.
inline constexpr long kThinFrom = 15000, kThinnedPoints = 5000;

// The thinning step for a file of `rows` samples: 1 below kThinFrom.
long thinning_step(long rows);

// " every N" for a plot command (nothing when step is 1).
std::string every_clause(long step);

// The caption's words for a thinning step: "", or " (every 4th sample drawn)".
std::string thinning_words(long step);

// What every figure's text needs to know of the run.
struct Labels {
  std::string title_head;  // "EXPERIMENT: " or ""
  std::string u;           // the output unit as shown ("" for the plant's own unit)
  std::string axis_u;      // what an output or error axis is labelled in
  std::string input_u;     // what the control input's axis is labelled in
  std::string output;      // the output's name: "position" (a motor), "output" (an LTI plant), or the config's
  std::string input;       // the input's name: "control input", or the config's
  PlotConfig cfg;
};

// The first, middle and last of the trials numbered up to `up_to` that have a per-sample
// file, each once, in order.
std::vector<const TrialRow*> first_middle_last(const RunData& run, int up_to = 1 << 30);

// The last trial that learned: a tune_pid run's last ILC trial (its validation trials
// follow), otherwise the run's last trial.
int learning_trials_end(const RunData& run, const Labels& l);

// The column's unit as shown: the part after `prefix`; "1" is the plant's own unit.
std::string column_unit(const std::string& column, const std::string& prefix, const Labels& l);

// The figures of plots_trials.cpp; each adds nothing when the run's data does not allow it.
void add_convergence(const RunData& run, const Labels& l, std::vector<Figure>& figs);
void add_synchronisation(const RunData& run, const Labels& l, std::vector<Figure>& figs);
void add_convergence_condition(const RunData& run, const Labels& l, std::vector<Figure>& figs);

// The figures of plots_signals.cpp; each adds nothing when the run's data does not allow it.
void add_error_overlay(const RunData& run, const Labels& l, std::vector<Figure>& figs);
void add_tracking(const RunData& run, const Labels& l, std::vector<Figure>& figs);
void add_input(const RunData& run, const Labels& l, std::vector<Figure>& figs);
void add_learned_map(const RunData& run, const Labels& l, std::vector<Figure>& figs);
void add_spectrum(const RunData& run, const Labels& l, std::vector<Figure>& figs);

}  // namespace iterum::supervisor::plots_detail
