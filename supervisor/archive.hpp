// run.mat: one file per run that opens anywhere, MATLAB `load` and Python's h5py alike: a
// MATLAB v7.3 MAT-file (HDF5 underneath), written by matio from the run's files on disk,
// so it holds exactly what they hold and a column added to a file appears in it with no
// change here. Layout (README, "What the default run prints, and where its files go"):
//
//   signals.<column>      samples x trials: trial_NNN.csv's columns, column t = trial t
//   <stem>.<column>       the same for every other per-trial file <stem>_NNN.csv (estimates)
//   trials.<column>       trials x 1: trials.csv's columns (a text column: a char matrix)
//   timing, convergence_condition, ripple_spectrum: those tables, the same way
//   learning_guard        .trial (events x 1), .reason (char matrix): summary.json's events
//   columns.<group>       char matrix: each group's file headers, in file order
//   units.<group>         char matrix: each header's unit suffix (position_um: um), "" none
//   config_yaml, summary_json, <name>_json: the config as run and every JSON file, as text
//   archive_version       1
//
// A missing trial (an interrupted run) is a column of NaN; a shorter one is padded with NaN.
#pragma once

#include <string>
#include <vector>

namespace iterum::supervisor {

// The archive's name in a results directory.
inline constexpr const char* kArchiveFile = "run.mat";

// The unit a header names by the project's convention, `<quantity>_<unit>`: the longest
// '_'-separated suffix made of unit words (position_um: "um", b_m_per_V_s2: "m_per_V_s2",
// e_max: ""; the whole header is never a unit).
std::string unit_of(const std::string& header);

// A valid MATLAB identifier for a header (at most 63 characters; other characters as '_';
// a leading non-letter gets an 'x' before it), unique among `taken` (then _2, _3, ...).
std::string field_name(const std::string& header, const std::vector<std::string>& taken);

// Writes <dir>/run.mat from the files in `dir` (temporary name, then rename), whatever
// finished: an interrupted or failed run's archive holds its finished trials. Throws
// std::runtime_error naming the file when it cannot be written.
void write_archive(const std::string& dir);

}  // namespace iterum::supervisor
