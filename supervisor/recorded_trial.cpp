#include "supervisor/recorded_trial.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace iterum::supervisor {
namespace {

std::string trim(std::string s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  s = s.substr(first, s.find_last_not_of(" \t") - first + 1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (;;) {
    const auto comma = line.find(',', from);
    out.push_back(trim(line.substr(from, comma == std::string::npos ? std::string::npos : comma - from)));
    if (comma == std::string::npos) return out;
    from = comma + 1;
  }
}

// The whole field as a finite double (from_chars: exact, and independent of the locale).
bool parse_number(const std::string& field, double& v) {
  const char* first = field.data();
  const char* last = field.data() + field.size();
  if (first != last && *first == '+') ++first;
  const auto r = std::from_chars(first, last, v);
  return r.ec == std::errc() && r.ptr == last && first != last && std::isfinite(v);
}

std::string at(const std::string& path, int line) { return path + ":" + std::to_string(line) + ": "; }

std::string format_g(double v, int digits = 17) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

}  // namespace

int NumericCsv::column(const std::string& name) const {
  for (std::size_t j = 0; j < columns.size(); ++j) {
    if (columns[j] == name) return static_cast<int>(j);
  }
  return -1;
}

NumericCsv read_numeric_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RecordedTrialError(path + ": cannot read the file");
  NumericCsv csv;
  csv.path = path;
  std::vector<std::vector<double>> cols;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    std::vector<std::string> fields = split(line);
    if (csv.header_line == 0) {
      csv.header_line = n;
      for (std::size_t j = 0; j < fields.size(); ++j) {
        if (fields[j].empty()) throw RecordedTrialError(at(path, n) + "column " + std::to_string(j + 1) + " has no name");
        for (std::size_t i = 0; i < j; ++i) {
          if (fields[i] == fields[j]) throw RecordedTrialError(at(path, n) + "column '" + fields[j] + "' appears twice");
        }
      }
      csv.columns = std::move(fields);
      cols.resize(csv.columns.size());
      continue;
    }
    if (fields.size() != csv.columns.size()) {
      throw RecordedTrialError(at(path, n) + std::to_string(fields.size()) + " fields, the header (line " +
                               std::to_string(csv.header_line) + ") names " + std::to_string(csv.columns.size()));
    }
    for (std::size_t j = 0; j < fields.size(); ++j) {
      double v = 0.0;
      if (!parse_number(fields[j], v)) {
        throw RecordedTrialError(at(path, n) + csv.columns[j] + ": '" + fields[j] + "' is not a finite number");
      }
      cols[j].push_back(v);
    }
    csv.lines.push_back(n);
  }
  if (csv.header_line == 0) throw RecordedTrialError(path + ": no header line (the file is empty)");
  for (const auto& c : cols) csv.values.push_back(Eigen::Map<const Eigen::VectorXd>(c.data(), static_cast<Eigen::Index>(c.size())));
  return csv;
}

namespace {
// The column `name`, which the format requires.
const Eigen::VectorXd& required(const NumericCsv& csv, const std::string& name) {
  const int j = csv.column(name);
  if (j < 0) {
    std::string have;
    for (const auto& c : csv.columns) have += (have.empty() ? "" : ", ") + c;
    throw RecordedTrialError(at(csv.path, csv.header_line) + "no column " + name + " (the header names " + have + ")");
  }
  return csv.values[static_cast<std::size_t>(j)];
}

// Rows k = 0..N at t_0 + k h, h the config's sample time (within 0.1 % of h: what a
// target's exported time stamps round to). t_0 may be any time: the target's clock.
void check_samples(const NumericCsv& csv, const config::ExperimentConfig& cfg) {
  const Eigen::Index n = cfg.samples_per_trial();
  if (csv.rows() != n) {
    const int line = csv.rows() > n ? csv.lines[static_cast<std::size_t>(n)] : csv.rows() > 0 ? csv.lines.back() : csv.header_line;
    throw RecordedTrialError(at(csv.path, line) + std::to_string(csv.rows()) + " samples, the config's trial has " +
                             std::to_string(n) + " (k = 0.." + std::to_string(n - 1) + " at h = " + format_g(cfg.sample_time_s, 6) +
                             " s)" + (csv.rows() > n ? ": the first sample past it is here" : ""));
  }
  const Eigen::VectorXd& t = required(csv, "time_s");
  const double h = cfg.sample_time_s;
  for (Eigen::Index k = 1; k < n; ++k) {
    const double expected = t[0] + static_cast<double>(k) * h;
    if (std::abs(t[k] - expected) > 1e-3 * h) {
      throw RecordedTrialError(at(csv.path, csv.lines[static_cast<std::size_t>(k)]) + "time_s: " + format_g(t[k], 10) +
                               " is not t_0 + k h = " + format_g(expected, 10) + " (k = " + std::to_string(k) +
                               ", h = " + format_g(h, 6) + " s, the config's sample time)");
    }
  }
}
}  // namespace

RecordedTrial read_recorded_trial(const std::string& path, const config::ExperimentConfig& cfg) {
  const NumericCsv csv = read_numeric_csv(path);
  const std::string& unit = cfg.output.unit;
  const std::vector<std::string> names{"time_s", "reference_" + unit, "output_" + unit, "input_V"};
  for (const auto& name : names) required(csv, name);  // every missing column before the counts
  check_samples(csv, cfg);
  RecordedTrial r;
  const double scale = cfg.output.scale;  // metres -> output unit
  r.reference_m = required(csv, names[1]) / scale;
  r.output_m = required(csv, names[2]) / scale;
  r.input_V = required(csv, names[3]);
  for (const auto& c : csv.columns) {
    if (std::find(names.begin(), names.end(), c) == names.end()) r.ignored_columns.push_back(c);
  }
  return r;
}

std::string recorded_trial_csv(const config::ExperimentConfig& cfg, const roles::TrialData& d) {
  const std::string& unit = cfg.output.unit;
  std::string csv = "time_s,reference_" + unit + ",output_" + unit + ",input_V\n";
  csv.reserve(static_cast<std::size_t>(d.samples()) * 72 + csv.size());
  for (Eigen::Index k = 0; k < d.samples(); ++k) {
    csv += format_g(static_cast<double>(k) * cfg.sample_time_s, 10);
    for (double v : {d.reference_m[k] * cfg.output.scale, d.position_m[k] * cfg.output.scale, d.control_V[k]}) {
      csv += ',';
      csv += format_g(v);
    }
    csv += '\n';
  }
  return csv;
}

std::string update_csv(const config::ExperimentConfig& cfg, const roles::LearningUpdate& u) {
  if (u.pid_gains.size() > 0 || u.reference_m.size() > 0) {
    throw std::invalid_argument("the learning law's update sets new feedback gains or replaces the reference: not "
                                "signals a target can load");
  }
  const Eigen::Index n = cfg.samples_per_trial();
  for (const auto* v : {&u.reference_offset_m, &u.feedforward_V}) {
    if (v->size() != 0 && v->size() != n) throw std::invalid_argument("the update does not fit the config's trial");
  }
  const std::string& unit = cfg.output.unit;
  std::string csv = "time_s,reference_offset_" + unit + ",feedforward_V\n";
  csv.reserve(static_cast<std::size_t>(n) * 56 + csv.size());
  for (Eigen::Index k = 0; k < n; ++k) {
    csv += format_g(static_cast<double>(k) * cfg.sample_time_s, 10);  // as trial_NNN.csv's time
    csv += ',';
    csv += format_g(u.reference_offset_m.size() ? u.reference_offset_m[k] * cfg.output.scale : 0.0);
    csv += ',';
    csv += format_g(u.feedforward_V.size() ? u.feedforward_V[k] : 0.0);
    csv += '\n';
  }
  return csv;
}

roles::LearningUpdate read_update_csv(const std::string& path, const config::ExperimentConfig& cfg) {
  const NumericCsv csv = read_numeric_csv(path);
  const std::string offset = "reference_offset_" + cfg.output.unit;
  for (const auto& name : {std::string("time_s"), offset, std::string("feedforward_V")}) required(csv, name);
  check_samples(csv, cfg);
  roles::LearningUpdate u;
  u.reference_offset_m = required(csv, offset) / cfg.output.scale;
  u.feedforward_V = required(csv, "feedforward_V");
  return u;
}

}  // namespace iterum::supervisor
