// The files of learning from trials measured elsewhere (iterum learn, learn_series.hpp): a
// target that cannot speak DDS (dSPACE, Simulink Real-Time, a PLC) runs a trial and exports
// it as CSV; the next trial's learned signals go back to it as CSV. Both formats are in
// README, "Learning from recorded trials".
//
// Recorded trial: a header of column names, then one row per sample k = 0..N:
//   time_s, reference_<unit>, output_<unit>, input_V     (any order; other columns ignored)
// with <unit> the config's experiment.output_unit. Update: time_s,
// reference_offset_<unit>, feedforward_V, numbers as %.17g (they read back bit for bit).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/config.hpp"
#include "core/roles.hpp"

namespace iterum::supervisor {

// A file that cannot be used as it is: the message names the file, line and column.
class RecordedTrialError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A CSV of numbers under a header of names, read strictly: every row has the header's
// number of fields, each a finite number. Lines starting with '#' and empty lines are
// skipped; \r\n line ends, a UTF-8 byte-order mark and quoted names are accepted (what
// Windows tools export).
struct NumericCsv {
  std::string path;
  std::vector<std::string> columns;
  std::vector<Eigen::VectorXd> values;  // per column, one entry per row
  std::vector<int> lines;               // the file line of each row
  int header_line = 0;
  int column(const std::string& name) const;  // its index, -1 when there is none
  Eigen::Index rows() const { return static_cast<Eigen::Index>(lines.size()); }
};
NumericCsv read_numeric_csv(const std::string& path);  // throws RecordedTrialError

// One trial as the target measured it, at k = 0..N, in the plant's units (metres; an LTI
// plant's own unit): x_d (without the learned offset), the output y and the input u.
struct RecordedTrial {
  Eigen::VectorXd reference_m, output_m, input_V;
  std::vector<std::string> ignored_columns;  // columns the format does not name
};

// Throws RecordedTrialError: a missing or repeated column, a sample count other than the
// config's trial (N + 1), a time column that does not advance by the sample time.
RecordedTrial read_recorded_trial(const std::string& path, const config::ExperimentConfig& cfg);

// A trial in the recorded format, numbers as %.17g: what a target exports (a simulated one:
// the tests; a run's trial, to learn from it elsewhere).
std::string recorded_trial_csv(const config::ExperimentConfig& cfg, const roles::TrialData& d);

// The next trial's signals as a target loads them: both columns always (zeros where the
// law learns none), so the target's loader has one shape. Throws std::invalid_argument
// for an update that is not signals (new feedback gains, a replaced reference).
std::string update_csv(const config::ExperimentConfig& cfg, const roles::LearningUpdate& u);
// The inverse (a target harness in C++, the tests): the signals of an update file.
roles::LearningUpdate read_update_csv(const std::string& path, const config::ExperimentConfig& cfg);

}  // namespace iterum::supervisor
