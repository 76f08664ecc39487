// trajectory: the reference of one trial: a minimum-jerk move (2.29), a constant velocity
// (section 2.3), one period of a sinusoid or a step.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/config_sections.hpp"

namespace iterum::config::sections {
using namespace schema;

const SectionSpec& trajectory_spec() {
  static const std::string jerk = "trajectory.type: minimum_jerk";
  static const SectionSpec spec{
      "the reference of one trial, which must stay within the plant's travel and end stops",
      {
          choice("type", {"minimum_jerk", "constant_velocity", "sinusoid", "step", "file"}, std::nullopt,
                 "minimum_jerk (2.29); constant_velocity (section 2.3); sinusoid: one period per trial; step; file: "
                 "a CSV of time_s and one column per axis, in the output unit, sampled at experiment.sample_time_s"),
          text("file", std::nullopt, "the reference's CSV (relative to the config's folder): header time_s,NAME,...; "
               "one row per sample from t = 0, the trial as long as the file")
              .only_when("trajectory.type: file"),
          whole("column", std::nullopt, "", "which value column (after time_s) is this axis' reference", at_least(1))
              .if_absent("the axis' number (1: the first axis)")
              .only_when("trajectory.type: file"),
          number("start_m", 0.0, "m (or output unit)", "where the trial starts; a sinusoid's offset"),
          number("distance_m", std::nullopt, "m", "length of the move").only_when(jerk),
          number("move_time_s", std::nullopt, "s", "duration of the move (the trial: twice it with return_to_start)",
                 positive())
              .only_when(jerk),
          flag("return_to_start", true, "move back to start_m in a second move_time_s").only_when(jerk),
          number("velocity_m_s", std::nullopt, "m/s", "the constant velocity",
                 rule("!= 0", [](double v) { return v != 0.0; }, "must not be zero"))
              .only_when("trajectory.type: constant_velocity"),
          number("duration_s", std::nullopt, "s", "the trial's duration", positive())
              .only_when("trajectory.type: constant_velocity, step"),
          number("amplitude", std::nullopt, "m (or output unit)", "the sinusoid's amplitude; the step's size")
              .only_when("trajectory.type: sinusoid, step"),
          number("period_s", std::nullopt, "s", "the sinusoid's period: the trial", positive())
              .only_when("trajectory.type: sinusoid"),
          number("phase_rad", 0.0, "rad", "offset + amplitude sin(2 pi t / period + phase)")
              .only_when("trajectory.type: sinusoid"),
          number("step_time_s", 0.0, "s", "start_m until then, start_m + amplitude from then on", non_negative())
              .only_when("trajectory.type: step"),
      }};
  return spec;
}

namespace {
// trajectory.type: file: the CSV read whole and checked here, each problem "FILE:LINE: what"
// (the CSV's own line), so a bad reference never reaches a run.
void read_reference_file(Section& s, ExperimentConfig& c) {
  auto& t = c.trajectory;
  const std::string given = s.text("file");
  const std::filesystem::path base = std::filesystem::path(c.source_file).parent_path();
  const std::filesystem::path path = std::filesystem::path(given).is_absolute() ? std::filesystem::path(given) : base / given;
  t.file = path.string();
  t.column = s.has("column") ? s.whole("column") : c.axis_index + 1;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) s.fail("file", t.file + ": not a readable file");
  std::ifstream in(path);
  if (!in) s.fail("file", t.file + ": cannot open");
  const auto bad = [&](long line, const std::string& what) {
    throw ConfigError(t.file + ":" + std::to_string(line) + ": " + what + " (trajectory.file of " + c.source_file + ")");
  };
  std::string row;
  long line = 0;
  std::size_t columns = 0;
  const double h = c.sample_time_s;
  t.samples_m.clear();
  while (std::getline(in, row)) {
    ++line;
    if (!row.empty() && row.back() == '\r') row.pop_back();
    if (row.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(row);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (columns == 0) {  // the header
      if (cells.empty() || cells[0] != "time_s") bad(line, "the header must begin with time_s, got '" + row + "'");
      columns = cells.size();
      if (static_cast<std::size_t>(t.column) >= columns) {
        bad(line, "no value column " + std::to_string(t.column) + " (the file has " + std::to_string(columns - 1) +
                      "; trajectory.column)");
      }
      continue;
    }
    if (cells.size() != columns) {
      bad(line, std::to_string(cells.size()) + " values, the header has " + std::to_string(columns));
    }
    double v[2];
    for (int j = 0; j < 2; ++j) {
      const std::string& cell = cells[j == 0 ? 0 : static_cast<std::size_t>(t.column)];
      char* end = nullptr;
      v[j] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size() || !std::isfinite(v[j])) {
        bad(line, "'" + cell + "' is not a finite number");
      }
    }
    const double expected = static_cast<double>(t.samples_m.size()) * h;
    if (std::abs(v[0] - expected) > 1e-3 * h) {
      std::ostringstream os;
      os.precision(12);
      os << "time " << v[0] << " s, expected " << expected << " s: the file must be sampled at experiment.sample_time_s ("
         << h << " s) from 0, one row per sample";
      bad(line, os.str());
    }
    if (t.samples_m.size() >= 5'000'001) bad(line, "more than 5 million samples per trial");
    t.samples_m.push_back(v[1] / c.output.scale);  // the output unit, in the plant's base unit
  }
  if (columns == 0) bad(line, "empty: expected a header time_s,... and one row per sample");
  if (t.samples_m.size() < 2) bad(line, "a trial must span at least two samples");
  t.duration_s = static_cast<double>(t.samples_m.size() - 1) * h;
  t.start_m = t.samples_m.front();
}
}  // namespace

void read_trajectory(Section& top, ExperimentConfig& c) {
  Section s = top.child("trajectory");
  auto& t = c.trajectory;
  const std::string ttype = s.choice("type");
  const bool jerk = ttype == "minimum_jerk";
  t.type = jerk ? TrajectoryType::kMinimumJerk
           : ttype == "sinusoid" ? TrajectoryType::kSinusoid
           : ttype == "step"     ? TrajectoryType::kStep
           : ttype == "file"     ? TrajectoryType::kFile
                                 : TrajectoryType::kConstantVelocity;
  t.start_m = s.number("start_m");
  std::string extent_key;
  double extent = 0.0;
  if (t.type == TrajectoryType::kFile) {
    read_reference_file(s, c);
    extent_key = "file";
  } else if (jerk) {
    t.distance_m = s.number("distance_m");
    t.move_time_s = s.number("move_time_s");
    t.return_to_start = s.boolean("return_to_start");
    extent_key = "distance_m";
    extent = t.distance_m;
  } else if (t.type == TrajectoryType::kConstantVelocity) {
    t.velocity_m_s = s.number("velocity_m_s");
    t.duration_s = s.number("duration_s");
    extent_key = "duration_s";
    extent = t.velocity_m_s * t.duration_s;
  } else if (t.type == TrajectoryType::kSinusoid) {
    t.amplitude = s.number("amplitude");  // start_m is the offset
    t.duration_s = s.number("period_s");
    t.phase_rad = s.number("phase_rad");
    extent_key = "amplitude";
  } else {
    t.amplitude = s.number("amplitude");  // the step's size
    t.step_time_s = s.number("step_time_s");
    t.duration_s = s.number("duration_s");
    extent_key = "amplitude";
    extent = t.amplitude;
  }
  double lo = std::min(t.start_m, t.start_m + extent);
  double hi = std::max(t.start_m, t.start_m + extent);
  if (t.type == TrajectoryType::kSinusoid) {
    lo = t.start_m - std::abs(t.amplitude);
    hi = t.start_m + std::abs(t.amplitude);
  } else if (t.type == TrajectoryType::kFile) {
    lo = *std::min_element(t.samples_m.begin(), t.samples_m.end());
    hi = *std::max_element(t.samples_m.begin(), t.samples_m.end());
  }
  if ((lo < 0.0 && c.plant.type == PlantType::kPmlm) || hi > c.plant.travel_m) {
    std::ostringstream os;
    os << "the move from " << t.start_m << " m over " << extent << " m leaves the plant's travel [0, "
       << c.plant.travel_m << "] m (plant.travel_m)";
    s.fail(s.has(extent_key) ? extent_key : "start_m", os.str());
  }
  const auto& lim = c.plant.limits;
  if (lim.end_stops && (lo <= lim.end_stop_low_m || hi >= lim.end_stop_high_m)) {
    std::ostringstream os;
    os << "the move [" << lo << ", " << hi << "] m reaches the end stops [" << lim.end_stop_low_m << ", "
       << lim.end_stop_high_m << "] m (plant.limits.end_stops_m)";
    s.fail(s.has(extent_key) ? extent_key : "start_m", os.str());
  }
  const std::string period_key = jerk                                   ? "move_time_s"
                                 : t.type == TrajectoryType::kSinusoid ? "period_s"
                                 : t.type == TrajectoryType::kFile     ? "file"
                                                                       : "duration_s";
  if (t.type == TrajectoryType::kStep && t.step_time_s >= t.duration_s) s.fail("step_time_s", "must lie within the trial");
  if (c.period_s() / c.sample_time_s > 5e6) s.fail(period_key, "more than 5 million samples per trial");
  if (c.period_s() / c.sample_time_s < 2) s.fail(period_key, "a trial must span at least two samples");
  // A trial is a whole number of samples: a period between two would be rounded silently.
  const double samples = c.period_s() / c.sample_time_s;
  if (std::abs(samples - std::round(samples)) > 1e-6 * std::max(1.0, samples)) {
    const double scale = jerk && t.return_to_start ? 2.0 : 1.0;  // the key's value is the period / scale
    std::ostringstream os;
    os.precision(12);
    os << "the trial (" << c.period_s() << " s) is not a whole number of samples of " << c.sample_time_s
       << " s: the nearest valid values are " << std::floor(samples) * c.sample_time_s / scale << " and "
       << std::ceil(samples) * c.sample_time_s / scale;
    s.fail(period_key, os.str());
  }
  s.done();
}

}  // namespace iterum::config::sections
