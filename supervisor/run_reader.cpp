#include "supervisor/run_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/text.hpp"

namespace iterum::supervisor {
namespace {
namespace fs = std::filesystem;

// trials.csv's rows (a row needs trial, e_max, e_rms), then timing.csv's wall times.
void read_trials(RunData& run) {
  const std::string path = run.dir + "/trials.csv";
  std::ifstream file(path, std::ios::binary);
  run.has_trials_csv = static_cast<bool>(file);
  std::string line;
  std::getline(file, line);  // header
  // By name: a column may be added (a law's rollout, a figure of its own).
  const auto head = text::split(line, ',');
  std::size_t rollout = 0;  // its column, 0: none
  for (std::size_t i = 1; i < head.size(); ++i) {
    if (head[i] == "rollout") rollout = i;
  }
  run.has_rollouts = rollout > 0;
  const std::size_t saturated = static_cast<std::size_t>(std::find(head.begin(), head.end(), "saturated") - head.begin());
  while (std::getline(file, line)) {
    const auto f = text::split(line, ',');
    if (f.size() < 3) continue;
    TrialRow r;
    char* end = nullptr;
    r.trial = static_cast<int>(std::strtol(f[0].c_str(), &end, 10));
    if (end == f[0].c_str()) continue;
    r.e_max = std::strtod(f[1].c_str(), nullptr);
    r.e_rms = std::strtod(f[2].c_str(), nullptr);
    if (f.size() > 3) r.lag = static_cast<int>(std::strtol(f[3].c_str(), nullptr, 10));
    if (f.size() > 4) r.held = static_cast<int>(std::strtol(f[4].c_str(), nullptr, 10));
    if (rollout > 0 && f.size() > rollout) r.rollout = f[rollout];
    if (saturated < f.size()) r.saturated = std::strtol(f[saturated].c_str(), nullptr, 10);
    run.trials.push_back(r);
  }
  std::istringstream timing(read_text_file(run.dir + "/timing.csv"));
  std::getline(timing, line);
  while (std::getline(timing, line)) {
    const auto f = text::split(line, ',');
    if (f.size() < 2) continue;
    const int t = static_cast<int>(std::strtol(f[0].c_str(), nullptr, 10));
    for (auto& r : run.trials) {
      if (r.trial == t) r.wall_s = std::strtod(f[1].c_str(), nullptr);
    }
  }
}

}  // namespace

// trial_NNN.csv's first axis: time_s, reference, adjusted_reference, OUTPUT, error, INPUT,
// applied (supervisor/results.cpp); the output and input are named by the config.
int CsvShape::output_column() const {
  return columns.size() >= 7 && text::starts_with(columns[2], "adjusted_reference_") ? 4 : index("position_");
}
int CsvShape::input_column() const {
  return columns.size() >= 7 && text::starts_with(columns[2], "adjusted_reference_") ? 6 : index("control_");
}

int CsvShape::index(const std::string& prefix) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (text::starts_with(columns[i], prefix)) return static_cast<int>(i) + 1;
  }
  return 0;
}

bool RunData::has_file(const std::string& name) const {
  std::error_code ec;
  return fs::is_regular_file(dir + "/" + name, ec);
}

const TrialRow* RunData::find_trial(int t) const {
  for (auto it = trials.rbegin(); it != trials.rend(); ++it) {
    if (it->trial == t) return &*it;
  }
  return nullptr;
}

double RunData::summary_number(const char* key, double fallback) const {
  const auto it = summary.find(key);
  return it != summary.end() && it->is_number() ? it->get<double>() : fallback;
}

std::string trial_file(const char* stem, int trial) {
  char name[48];
  std::snprintf(name, sizeof name, "%s_%03d.csv", stem, trial);
  return name;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

CsvShape scan_csv(const std::string& path) {
  CsvShape s;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return s;
  s.columns = text::split(line, ',');
  s.nonzero.assign(s.columns.size(), false);
  while (std::getline(in, line)) {
    ++s.rows;
    const char* p = line.c_str();
    for (std::size_t c = 0; c < s.columns.size() && *p; ++c) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p) break;
      if (v != 0.0) s.nonzero[c] = true;
      if (c == 0) (s.rows == 1 ? s.first : s.last) = v;
      p = end;
      if (*p == ',') ++p;
    }
  }
  return s;
}

std::vector<std::vector<double>> read_columns(const std::string& path, const std::vector<int>& cols, long step) {
  std::vector<std::vector<double>> out(cols.size());
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return out;  // header
  const int widest = cols.empty() ? 0 : *std::max_element(cols.begin(), cols.end());
  std::vector<double> row(static_cast<std::size_t>(widest) + 1, NAN);
  for (long k = 0; std::getline(in, line); ++k) {
    if (k % step) continue;
    const char* p = line.c_str();
    const char* const stop = p + line.size();
    for (int c = 1; c <= widest; ++c) {
      // from_chars, not strtod: the same correctly rounded double, several times faster
      // (run.mat reads every sample of every trial).
      while (p < stop && *p == ' ') ++p;
      const auto [end, ec] = std::from_chars(p, stop, row[static_cast<std::size_t>(c)]);
      if (ec != std::errc()) row[static_cast<std::size_t>(c)] = NAN;
      p = end;
      while (p < stop && *p != ',') ++p;
      if (p < stop) ++p;
    }
    for (std::size_t i = 0; i < cols.size(); ++i) out[i].push_back(row[static_cast<std::size_t>(cols[i])]);
  }
  return out;
}

RunData read_run(const std::string& dir) {
  RunData run;
  run.dir = dir;
  if (const std::string text = read_text_file(dir + "/summary.json"); !text.empty()) {
    try {
      run.summary = nlohmann::json::parse(text);
    } catch (const std::exception& e) {
      run.summary_error = e.what();
    }
  }
  if (!run.summary.is_object()) run.summary = nlohmann::json::object();  // e.g. a bare number
  auto field = [&](const char* key) -> std::string {
    const auto it = run.summary.find(key);
    if (it != run.summary.end() && it->is_string()) return it->get<std::string>();
    if (it != run.summary.end() && it->is_number()) return it->dump();
    return {};
  };
  run.experiment = field("experiment");
  run.config_file = field("config_file");
  run.mode = field("mode");
  run.timing = field("timing");
  run.status = field("status");
  run.unit = field("unit");
  read_trials(run);
  run.trials_planned = static_cast<int>(run.summary_number("trials_planned", -1));
  run.wall_time_s = run.summary_number("wall_time_s", -1);
  run.sample_time_s = run.summary_number("sample_time_s", 0);
  if (!run.trials.empty()) run.last_trial = scan_csv(dir + "/" + trial_file("trial", run.trials.back().trial));
  if (run.unit.empty()) {  // from the header: error_<unit>
    const int e = run.last_trial.index("error_");
    if (e > 0) run.unit = run.last_trial.columns[static_cast<std::size_t>(e - 1)].substr(6);
  }
  run.samples_per_trial =
      static_cast<long>(run.summary_number("samples_per_trial", static_cast<double>(run.last_trial.rows)));
  return run;
}

}  // namespace iterum::supervisor
