#include "supervisor/results.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace iterum::supervisor {
namespace fs = std::filesystem;

std::string temporary_path(const std::string& path) {
  const fs::path target(path);
  return (target.parent_path() / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()))).string();
}

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string tmp = temporary_path(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
  }
  rename_into_place(tmp, path);
}

void rename_into_place(const std::string& tmp, const std::string& path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  const bool synced = fd >= 0 && ::fsync(fd) == 0;
  const std::string why = synced ? "" : std::strerror(errno);
  if (fd >= 0) ::close(fd);
  if (!synced) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + tmp + ": " + why);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename to " + path + ": " + std::strerror(errno));
  }
}

namespace {
void append_number(std::string& out, const char* fmt, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, fmt, v);
  out += buf;
}
}  // namespace

ResultsWriter::ResultsWriter(std::string dir, const config::ExperimentConfig& cfg) : dir_(std::move(dir)), cfg_(cfg) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot create results directory " + dir_ + ": " + ec.message());
  write_file_atomically(dir_ + "/config.yaml", cfg.as_run_yaml);
}

namespace {
// Which of a trial's signals an axis configured so can make other than zero: the others
// are left out of its CSV (a chapter 5 run has no feedback and no RBF).
struct Columns {
  bool x_ilc, x_rbf, feedback, feedforward;
};
Columns columns_of(const config::ExperimentConfig& a) {
  const bool learns = a.learning.law != config::LearningLaw::kNone && a.learning.law != config::LearningLaw::kRbf;
  return {learns && a.learning.target == config::LearningTarget::kReference, a.learning.has_rbf(), a.controller.feedback,
          a.controller.feedforward != config::FeedforwardType::kNone ||
              (learns && a.learning.target == config::LearningTarget::kFeedforward)};
}
}  // namespace

std::vector<std::string> trial_columns(const config::ExperimentConfig& cfg) {
  std::vector<std::string> names{"time_s"};
  for (int a = 0; a < cfg.axes(); ++a) {
    const auto& ac = cfg.axis(a);
    const std::string ax = cfg.axes() > 1 ? "_" + ac.axis_name : "";
    const std::string u = ax + "_" + cfg.output.unit, v = ax + "_" + ac.signals.input_unit;
    const Columns c = columns_of(ac);
    for (const std::string& n : {"reference" + u, "adjusted_reference" + u, ac.signals.output + u, "error" + u,
                                 ac.signals.input + v, "applied" + v}) {
      names.push_back(n);
    }
    if (c.x_ilc) names.push_back("x_ilc" + u);
    if (c.x_rbf) names.push_back("x_rbf" + u);
    if (c.feedback) names.push_back("feedback" + v);
    if (c.feedforward) names.push_back("feedforward" + v);
  }
  return names;
}

void ResultsWriter::write_trial(const roles::TrialData& d, const TrialSummary& s) {
  const double scale = cfg_.output.scale;
  // Per-sample file: time, then per axis its reference, adjusted reference, output, error,
  // command and applied input, then the parts (Figure 3.12) the axis has: x_ILC, x_RBF,
  // feedback and feedforward.
  std::string csv;
  const auto names = trial_columns(cfg_);
  csv.reserve(static_cast<std::size_t>(d.samples()) * 16 * names.size() + 256);
  for (std::size_t i = 0; i < names.size(); ++i) csv += (i ? "," : "") + names[i];
  csv += '\n';
  const Eigen::Index n = d.samples_per_axis();
  std::vector<Columns> cols;
  for (int a = 0; a < d.axes; ++a) cols.push_back(columns_of(cfg_.axis(a)));
  for (Eigen::Index k = 0; k < n; ++k) {
    append_number(csv, "%.10g", static_cast<double>(k) * cfg_.sample_time_s);
    for (int a = 0; a < d.axes; ++a) {
      const Eigen::Index i = a * n + k;
      const double r = d.reference_m[i];
      const double y = d.position_m[i];
      const double adjusted = r + d.reference_offset_m[i] + d.rbf_offset_m[i];
      const Columns& c = cols[static_cast<std::size_t>(a)];
      const auto put = [&](double v) {
        csv += ',';
        append_number(csv, "%.10g", v);
      };
      for (double v : {r * scale, adjusted * scale, y * scale, (r - y) * scale, d.control_V[i], d.applied_V[i]}) put(v);
      if (c.x_ilc) put(d.reference_offset_m[i] * scale);
      if (c.x_rbf) put(d.rbf_offset_m[i] * scale);
      if (c.feedback) put(d.feedback_V[i]);
      if (c.feedforward) put(d.feedforward_V[i]);
    }
    csv += '\n';
  }
  char name[32];
  std::snprintf(name, sizeof name, "/trial_%03d.csv", d.trial);
  write_file_atomically(dir_ + name, csv);
  const auto est_names = roles::estimate_names(cfg_);
  if (!est_names.empty() && d.estimates.rows() == d.samples() &&
      d.estimates.cols() == static_cast<Eigen::Index>(est_names.size())) {
    // Figure 2.11's view: the online estimates over the trial (axis 0's).
    std::string est = "time_s";
    for (const auto& e : est_names) est += "," + e;
    est += '\n';
    for (Eigen::Index k = 0; k < n; ++k) {
      append_number(est, "%.10g", static_cast<double>(k) * cfg_.sample_time_s);
      for (Eigen::Index j = 0; j < d.estimates.cols(); ++j) {
        est += ',';
        append_number(est, "%.10g", d.estimates(k, j));
      }
      est += '\n';
    }
    std::snprintf(name, sizeof name, "/estimates_%03d.csv", d.trial);
    write_file_atomically(dir_ + name, est);
  }

  trials_.push_back(s);
  // The per-trial table: deterministic figures only (wall time goes to timing.csv).
  // Units in the header (the plant's own unit "1" has no suffix).
  const std::string u = cfg_.output.unit == "1" ? "" : "_" + cfg_.output.unit;
  // A law with probe rollouts adds their role as a last column (every other law's file is as it was).
  const bool rollouts = !trials_.front().rollout.empty();
  std::string table = "trial,e_max" + u + ",e_rms" + u + ",lag_trials,held_actuations,saturated,end_stop";
  // Several axes: each axis' figures after the run's (which are over every axis).
  for (int a = 0; cfg_.axes() > 1 && a < cfg_.axes(); ++a) {
    table += ",e_max_" + cfg_.axis(a).axis_name + u + ",e_rms_" + cfg_.axis(a).axis_name + u;
  }
  if (cfg_.synchronised()) table += ",e_max_sync" + u + ",e_rms_sync" + u;  // e1 - e2
  table += rollouts ? ",rollout\n" : "\n";
  std::string timing = "trial,wall_time_s\n";
  for (const auto& t : trials_) {
    table += std::to_string(t.trial);
    table += ',';
    append_number(table, "%.17g", t.metrics.e_max);
    table += ',';
    append_number(table, "%.17g", t.metrics.e_rms);
    table += ',' + std::to_string(t.lag_trials) + ',' + std::to_string(t.held_actuations) + ',' +
             std::to_string(t.limits.saturated) + ',' + std::to_string(t.limits.end_stop);
    for (const auto& m : t.axis_metrics) {
      table += ',';
      append_number(table, "%.17g", m.e_max);
      table += ',';
      append_number(table, "%.17g", m.e_rms);
    }
    if (t.sync_metrics) {
      table += ',';
      append_number(table, "%.17g", t.sync_metrics->e_max);
      table += ',';
      append_number(table, "%.17g", t.sync_metrics->e_rms);
    }
    table += rollouts ? "," + t.rollout + '\n' : "\n";
    timing += std::to_string(t.trial) + ',';
    append_number(timing, "%.6f", t.wall_time_s);
    timing += '\n';
  }
  write_file_atomically(dir_ + "/trials.csv", table);
  write_file_atomically(dir_ + "/timing.csv", timing);
}

void ResultsWriter::write_summary(const std::string& mode, double wall_time_s, const std::string& status) {
  nlohmann::ordered_json j;
  j["experiment"] = cfg_.name;
  j["config_file"] = cfg_.source_file;
  j["status"] = status;
  j["mode"] = mode;
  j["timing"] = config::timing_name(cfg_.timing);
  j["trials_planned"] = cfg_.trials;
  j["trials_completed"] = trials_.size();
  j["sample_time_s"] = cfg_.sample_time_s;
  j["samples_per_trial"] = cfg_.samples_per_trial();
  j["unit"] = cfg_.output.unit;
  // What the signals are called (each axis' own, with several).
  auto signals = nlohmann::ordered_json::array();
  for (int a = 0; a < cfg_.axes(); ++a) {
    const auto& ac = cfg_.axis(a);
    signals.push_back({{"axis", ac.axis_name},
                       {"output", ac.signals.output},
                       {"output_unit", cfg_.output.unit},
                       {"input", ac.signals.input},
                       {"input_unit", ac.signals.input_unit}});
  }
  j["signals"] = signals;
  auto rows = nlohmann::ordered_json::array();
  for (const auto& t : trials_) {
    rows.push_back({{"trial", t.trial},
                    {"e_max", t.metrics.e_max},
                    {"e_rms", t.metrics.e_rms},
                    {"lag_trials", t.lag_trials},
                    {"held_actuations", t.held_actuations},
                    {"saturated", t.limits.saturated},
                    {"end_stop", t.limits.end_stop}});
    if (!t.rollout.empty()) rows.back()["rollout"] = t.rollout;
    for (std::size_t a = 0; a < t.axis_metrics.size(); ++a) {
      rows.back()["axes"][cfg_.axis(static_cast<int>(a)).axis_name] = {{"e_max", t.axis_metrics[a].e_max},
                                                                      {"e_rms", t.axis_metrics[a].e_rms}};
    }
    if (t.sync_metrics) rows.back()["sync"] = {{"e_max", t.sync_metrics->e_max}, {"e_rms", t.sync_metrics->e_rms}};
  }
  j["per_trial"] = rows;
  if (!trials_.empty()) {
    j["first"] = rows.front();
    j["last"] = rows.back();
    const auto names = roles::estimate_names(cfg_);
    const auto& est = trials_.back().final_estimates;
    if (!names.empty() && est.size() == static_cast<Eigen::Index>(names.size())) {
      nlohmann::ordered_json e;
      for (std::size_t i = 0; i < names.size(); ++i) e[names[i]] = est[static_cast<Eigen::Index>(i)];
      j["final_estimates"] = e;
    }
  }
  // Safety: what the plant's limits and the learning guard did over the run.
  int saturated = 0, end_stop = 0;
  for (const auto& t : trials_) {
    saturated += t.limits.saturated;
    end_stop += t.limits.end_stop;
  }
  j["limits"] = {{"saturated_samples", saturated}, {"end_stop_samples", end_stop}};
  auto guard = nlohmann::ordered_json::array();
  for (const auto& g : guard_events_) guard.push_back({{"trial", g.trial}, {"reason", g.reason}});
  j["learning_guard"] = {{"rejected_updates", guard_events_.size()}, {"events", guard}};
  if (health_) {
    // An open domain trusts every participant: who else wrote on the nodes' topics.
    auto writers = nlohmann::ordered_json::array();
    for (const auto& f : health_->foreign_writers) {
      writers.push_back({{"node", f.node},
                         {"topic", f.topic},
                         {"writer", f.writer},
                         {"expected", f.expected},
                         {"first_seen_trial", f.first_trial},
                         {"samples_dropped", f.samples}});
    }
    j["foreign_writers"] = {{"policy", health_->policy}, {"count", writers.size()}, {"writers", writers}};
    nlohmann::ordered_json by_node = nlohmann::ordered_json::object();
    auto above = nlohmann::ordered_json::array();
    for (const auto& [node, n] : health_->dropped) {
      by_node[node] = n;
      if (n > static_cast<std::uint64_t>(health_->dropped_warn)) above.push_back(node);
    }
    j["dropped_samples"] = {{"warn_above", health_->dropped_warn}, {"by_node", by_node}, {"above_threshold", above}};
  }
  j["wall_time_s"] = wall_time_s;
  write_file_atomically(dir_ + "/summary.json", j.dump(2) + "\n");
}

}  // namespace iterum::supervisor
