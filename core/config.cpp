// load_config: the file, the --set overrides, the sections (core/config_*.cpp, each
// declared with its reader), the files the config names, the digest.
#include "core/config.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "core/config_sections.hpp"

namespace iterum::config {
namespace {

using sections::Section;

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

// A copy of n built node by node, so it carries no position: a value from --set has no line
// in the file, and an error in it is reported as "(--set KEY=VALUE)" (Section::fail_at).
YAML::Node without_marks(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar: return YAML::Node(n.Scalar());
    case YAML::NodeType::Sequence: {
      YAML::Node out(YAML::NodeType::Sequence);
      for (const auto& e : n) out.push_back(without_marks(e));
      return out;
    }
    case YAML::NodeType::Map: {
      YAML::Node out(YAML::NodeType::Map);
      for (const auto& kv : n) out[kv.first.Scalar()] = without_marks(kv.second);
      return out;
    }
    default: return YAML::Node(YAML::NodeType::Null);
  }
}

void apply_override(YAML::Node root, const std::string& path, const std::string& value) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  YAML::Node cur = root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = cur[parts[i]];
    if (!next.IsDefined() || next.IsNull()) {
      cur[parts[i]] = YAML::Node(YAML::NodeType::Map);  // a section the file left out
      next = cur[parts[i]];
    } else if (!next.IsMap()) {
      throw ConfigError("--set " + path + "=" + value + ": '" + parts[i] + "' is not a section of the config");
    }
    cur.reset(next);
  }
  cur[parts.back()] = without_marks(YAML::Load(value));
}

// yaml-cpp keeps the first of two equal keys and drops the other without a word: a
// mapping that says kp twice must be refused, naming both lines. Iterative (a deep file
// must not overflow the stack here either).
void refuse_duplicate_keys(const std::string& path, const YAML::Node& root) {
  std::vector<std::pair<YAML::Node, std::string>> todo{{root, ""}};
  while (!todo.empty()) {
    auto [node, where] = todo.back();
    todo.pop_back();
    if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i) todo.emplace_back(node[i], where + "[" + std::to_string(i) + "]");
    } else if (node.IsMap()) {
      std::map<std::string, int> seen;  // key -> its first line
      for (const auto& kv : node) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
        const std::string full = where.empty() ? key : where + "." + key;
        const int line = kv.first.Mark().line + 1;
        if (!key.empty()) {
          if (const auto it = seen.find(key); it != seen.end()) {
            throw ConfigError(path + ":" + std::to_string(line) + ": " + full + ": duplicated key (first at line " +
                              std::to_string(it->second) + "); say it once");
          }
          seen.emplace(key, line);
        }
        todo.emplace_back(kv.second, full);
      }
    }
  }
}

// The file's text and its YAML mapping; every problem a ConfigError naming file and line.
YAML::Node load_yaml(const std::string& path, std::string& text) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(path, ec);  // follows links: a link to a config is a config
  if (fs::is_directory(status)) throw ConfigError(path + ": is a directory; give a config file (e.g. " + path + "/NAME.yaml)");
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    // A FIFO would block the read, a device never ends: only a regular file is read.
    throw ConfigError(path + ": not a regular file (a config is a YAML file)");
  }
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the config file");
  std::stringstream buf;
  buf << in.rdbuf();
  text = buf.str();
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {  // yaml-cpp's own message says only "bad file"
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": (document): nested " + std::to_string(e.depth()) +
                      " levels deep, beyond what the YAML reader takes; a config is a few levels deep");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(path + ":1: (document): the config must be a mapping of sections, e.g. experiment: ...");
  refuse_duplicate_keys(path, root);
  return root;
}

// The experiment's digest: everything but the deployment (dds, realtime) and thesis
// sections, as parsed, so hosts may differ in interfaces, peers, timeouts and scheduling but
// never in the experiment.
std::uint64_t experiment_digest(const YAML::Node& root) {
  YAML::Node experiment = YAML::Clone(root);
  experiment.remove("dds");
  experiment.remove("realtime");
  experiment.remove("thesis");
  YAML::Emitter canonical;
  canonical << experiment;
  return fnv1a(canonical.c_str());
}

}  // namespace

namespace sections {
const SectionSpec& axis_spec() {
  using namespace schema;
  // The overrides are the top-level sections' own keys, read by their readers once merged:
  // declared here as mappings, documented there.
  static const SectionSpec overrides{"keys of the top-level section of that name, for this axis", {}};
  static const SectionSpec spec{
      "one axis: its name and the sections it overrides (merged into the top level's)",
      {
          text("name", std::nullopt, "the axis' name (CSV columns NAME_AXIS_UNIT, plots, reports)"),
          section("plant", overrides, "keys of plant: that differ for this axis").if_absent("the top level's"),
          section("controller", overrides, "keys of controller: for this axis").if_absent("the top level's"),
          section("trajectory", overrides, "keys of trajectory: for this axis (every axis runs the same trial length)")
              .if_absent("the top level's"),
          section("signals", overrides, "keys of signals: for this axis").if_absent("the top level's"),
          section("learning", overrides, "keys of learning: for this axis (every axis learns with the same law)")
              .if_absent("the top level's"),
      }};
  return spec;
}

const SectionSpec& config_spec() {
  using namespace schema;
  static const SectionSpec spec{
      "one experiment",
      {
          section("experiment", experiment_spec(), "the experiment").if_absent(""),
          section("plant", plant_spec(), "the plant").if_absent(""),
          section("gantry", gantry_spec(), "two axes coupled by a cross beam (H-type gantry)")
              .if_absent("no coupling: the axes move on their own"),
          section("controller", controller_spec(), "the feedback controller").if_absent(""),
          section("trajectory", trajectory_spec(), "the reference of one trial").if_absent(""),
          section("tuning", tuning_spec(), "PID auto-tuning (chapter 4)").if_absent("required with task: tune_pid"),
          section("identification", identification_spec(), "ripple identification (section 2.3)")
              .if_absent("the defaults (task: identify_ripple)"),
          section("learning", learning_spec(), "the learning law").if_absent(""),
          section("supervisor", supervisor_spec(), "the learning supervisor"),
          section("dds", dds_spec(), "DDS (deployment)").if_absent("the defaults"),
          section("realtime", realtime_spec(), "real-time scheduling (deployment)").if_absent("the defaults"),
          section("thesis", thesis_spec(), "the thesis' figures").if_absent("none"),
          section("signals", signals_spec(), "names and units of the signals").if_absent("the plant's defaults"),
          entries("axes", axis_spec(), "several axes: each entry names an axis and overrides sections for it")
              .if_absent("one axis"),
      }};
  return spec;
}
}  // namespace sections

int ExperimentConfig::samples_per_trial() const {
  return static_cast<int>(std::lround(period_s() / sample_time_s)) + 1;
}

double ExperimentConfig::period_s() const {
  if (trajectory.type != TrajectoryType::kMinimumJerk) return trajectory.duration_s;
  return trajectory.return_to_start ? 2.0 * trajectory.move_time_s : trajectory.move_time_s;
}

const char* timing_name(TimingMode m) { return m == TimingMode::kLockstep ? "lockstep" : "realtime"; }

const char* foreign_writer_policy_name(ForeignWriterPolicy p) {
  return p == ForeignWriterPolicy::kFail ? "fail" : p == ForeignWriterPolicy::kIgnore ? "ignore" : "warn";
}

double output_scale(const std::string& unit) { return unit == "um" ? 1e6 : unit == "mm" ? 1e3 : 1.0; }

Overrides parse_overrides(const std::vector<std::string>& assignments) {
  Overrides out;
  for (const auto& a : assignments) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0 || a.find("..") != std::string::npos || a[0] == '.' ||
        a[eq - 1] == '.') {
      throw ConfigError("--set " + a + ": expected KEY.PATH=VALUE");
    }
    out.emplace_back(a.substr(0, eq), a.substr(eq + 1));
  }
  return out;
}

ThesisConfig load_thesis_section(const std::string& path) {
  std::string text;
  YAML::Node root = load_yaml(path, text);
  ThesisConfig t;
  Section top(path, root, "", sections::config_spec(), 0);
  sections::read_thesis(top, t);
  return t;
}

std::string schema_reference() { return schema::reference(sections::config_spec()); }

namespace {
// One axis' config from a mapping without axes: (the whole config for one axis).
ExperimentConfig read_sections(const std::string& path, const YAML::Node& root, int axis_index = 0) {
  ExperimentConfig c;
  c.source_file = path;
  c.axis_index = axis_index;
  Section top(path, root, "", sections::config_spec(), 0);
  sections::read_experiment(top, c);
  sections::read_plant(top, c);
  sections::read_gantry(top, c);
  sections::read_signals(top, c);
  sections::read_controller(top, c);
  sections::read_trajectory(top, c);
  sections::read_tuning(top, c);
  sections::read_identification(top, c);
  sections::read_learning(top, c);
  sections::read_supervisor(top, c);
  sections::read_dds(top, c);
  sections::read_realtime(top, c);
  sections::read_thesis(top, c.thesis);
  top.done();
  sections::resolve_files(c, root);
  if (c.plant.external && !c.plant.has_model) {
    // Without a model only the laws whose update needs none can run.
    const auto law = c.learning.law;
    const bool needs_model = law == LearningLaw::kGradientIlc || law == LearningLaw::kNormOptimalIlc ||
                             law == LearningLaw::kPredictiveIlc ||
                             (law == LearningLaw::kFilteredIlc && c.learning.filtered.model_inverse);
    if (needs_model) {
      Section l = top.child("learning");
      l.fail("law", "needs a model of the plant, and plant.type external has no plant.model: give one, or learn with "
             "p_type_ilc, filtered_ilc (gain or PD L), model_free_ilc or repetitive_control");
    }
  }
  return c;
}

// `over` merged into `base` as a new mapping (neither is changed; their nodes keep their
// marks, so an error in an axis' override names the axis entry's line).
YAML::Node merged(const YAML::Node& base, const YAML::Node& over) {
  if (!base || !base.IsMap() || !over.IsMap()) return over;
  YAML::Node m(YAML::NodeType::Map);
  for (const auto& kv : base) m[kv.first.Scalar()] = kv.second;
  for (const auto& kv : over) {
    const std::string k = kv.first.Scalar();
    m[k] = m[k] && m[k].IsMap() && kv.second.IsMap() ? merged(m[k], kv.second) : kv.second;
  }
  return m;
}

[[noreturn]] void fail_at(const std::string& path, const YAML::Node& n, const std::string& key, const std::string& what) {
  throw ConfigError(path + ":" + std::to_string(n.Mark().line + 1) + ": " + key + ": " + what);
}

// axes: one config per axis, the top level with the axis' sections merged in.
std::vector<ExperimentConfig> read_axes(const std::string& path, const YAML::Node& root) {
  const YAML::Node axes = root["axes"];
  if (!axes.IsSequence() || axes.size() < 2 || axes.size() > 16) {
    fail_at(path, axes, "axes", "a list of 2 to 16 axes, each a mapping (leave axes out for one axis)");
  }
  YAML::Node base(YAML::NodeType::Map);
  for (const auto& kv : root) {
    if (kv.first.Scalar() != "axes") base[kv.first.Scalar()] = kv.second;
  }
  std::vector<ExperimentConfig> out;
  std::set<std::string> names;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const YAML::Node e = axes[i];
    const std::string where = "axes[" + std::to_string(i) + "]";
    if (!e.IsMap()) fail_at(path, e, where, "each axis is a mapping: name: X, and the sections it overrides");
    YAML::Node r(YAML::NodeType::Map);
    for (const auto& kv : base) r[kv.first.Scalar()] = kv.second;
    std::string name;
    for (const auto& kv : e) {
      const std::string k = kv.first.Scalar();
      if (k == "name") {
        name = kv.second.IsScalar() ? kv.second.Scalar() : "";
        if (!sections::valid_signal_name(name)) fail_at(path, kv.first, where + ".name", "letters, digits, '_' (e.g. x)");
        if (!names.insert(name).second) fail_at(path, kv.first, where + ".name", "'" + name + "' names two axes");
        continue;
      }
      if (!sections::axis_spec().find(k)) {  // the sections an axis may override are axis_spec's
        fail_at(path, kv.first, where + "." + k,
                "not a section an axis overrides (name, plant, controller, trajectory, signals, learning); the "
                "experiment, DDS and deployment sections are the run's");
      }
      if (!kv.second.IsMap()) fail_at(path, kv.second, where + "." + k, "a mapping of the keys this axis changes");
      // A law of its own is refused below by name; merged, the top level's law section would
      // come along and be refused first as an unknown key.
      const bool own_law = k == "learning" && kv.second["law"] && root[k] && root[k]["law"] &&
                           kv.second["law"].Scalar() != root[k]["law"].Scalar();
      r[k] = own_law ? kv.second : merged(root[k], kv.second);
    }
    if (name.empty()) fail_at(path, e, where + ".name", "required value is missing (each axis is named, e.g. name: x)");
    try {
      out.push_back(read_sections(path, r, static_cast<int>(i)));
    } catch (const ConfigError& err) {
      // A key missing from a section the axis overrides: the merged section is a new mapping
      // without a line of its own; name the top level's section (or the axis entry) instead.
      const std::string what = err.what();
      if (what.rfind(path + ": ", 0) != 0) throw;  // it names its line
      const std::string rest = what.substr(path.size() + 2);
      const YAML::Node top = root[rest.substr(0, rest.find_first_of(".:"))];
      const YAML::Node at = top && top.Mark().line >= 0 ? top : e;
      const auto colon = rest.find(": ");
      if (colon == std::string::npos) throw;
      fail_at(path, at, rest.substr(0, colon), rest.substr(colon + 2) + " (" + where + ")");
    }
    out.back().axis_name = name;
    const auto& a = out.back();
    const auto& a0 = out.front();
    if (a.task != Task::kTrack) fail_at(path, e, where, "several axes track trajectories (experiment.task: track)");
    if (a.samples_per_trial() != a0.samples_per_trial()) {
      fail_at(path, e, where + ".trajectory",
              "a trial of " + std::to_string(a.samples_per_trial()) + " samples; axis " + a0.axis_name + "'s has " +
                  std::to_string(a0.samples_per_trial()) + ": every axis runs the same trial");
    }
    if (a.learning.law != a0.learning.law) {
      fail_at(path, e, where + ".learning.law", "every axis learns with the same law (its gains may differ)");
    }
    if (a.learning.law == LearningLaw::kModelFreeIlc) {
      fail_at(path, e, where + ".learning.law", "the model-free ILC's probe rollouts are of one axis");
    }
  }
  return out;
}
// What holds the axes together: a gantry couples two PMLM axes that share the integrator;
// one plant node per axis needs several.
void check_axes_together(const std::string& path, const YAML::Node& root, const ExperimentConfig& c) {
  if (c.gantry.enabled) {
    if (c.axes() != 2) fail_at(path, root["gantry"], "gantry", "couples two axes: give axes: with two entries");
    const auto &a = c.axis(0).plant, &b = c.axis(1).plant;
    if (b.type != PlantType::kPmlm) fail_at(path, root["axes"][1], "axes[1].plant.type", "a gantry's axes are PMLMs");
    if (a.substeps != b.substeps || a.pmlm.electrical_dynamics != b.pmlm.electrical_dynamics) {
      fail_at(path, root["axes"][1], "axes[1].plant",
              "the gantry's axes integrate together: the same substeps and electrical_dynamics for both");
    }
    if (a.reset_between_trials != b.reset_between_trials) {
      fail_at(path, root["axes"][1], "axes[1].plant.reset_between_trials", "the gantry resets as one");
    }
  }
  if (c.learning.cross_coupling.enabled) {
    const YAML::Node at = root["learning"] && root["learning"]["cross_coupling"] ? root["learning"]["cross_coupling"] : root;
    if (c.axes() != 2) fail_at(path, at, "learning.cross_coupling", "couples two axes: give axes: with two entries");
    const auto &x = c.axis(0).learning.cross_coupling, &y = c.axis(1).learning.cross_coupling;
    if (!y.enabled || x.gamma_p != y.gamma_p || x.lead != y.lead || x.q_order != y.q_order ||
        x.q_cutoff_hz != y.q_cutoff_hz) {
      fail_at(path, root["axes"][1], "axes[1].learning.cross_coupling", "the coupling is the pair's: set it once, at the top");
    }
  }
  if (c.dds.plant_nodes == PlantNodes::kPerAxis && c.axes() < 2) {
    fail_at(path, root["dds"]["plant_nodes"], "dds.plant_nodes", "per_axis needs several axes (axes:)");
  }
  if (c.dds.plant_nodes == PlantNodes::kPerAxis && c.axes() > 8) {  // WriterCensus::kMaxExpected
    fail_at(path, root["dds"]["plant_nodes"], "dds.plant_nodes", "per_axis serves at most 8 axes (a node each)");
  }
  if (c.dds.plant_nodes == PlantNodes::kPerAxis && c.plant.external) {
    fail_at(path, root["dds"]["plant_nodes"], "dds.plant_nodes", "an external plant's nodes are its own");
  }
}
}  // namespace

ExperimentConfig load_config(const std::string& path, const Overrides& overrides) {
  std::string original;
  YAML::Node root = load_yaml(path, original);
  for (const auto& [key, value] : overrides) {
    try {
      apply_override(root, key, value);
    } catch (const YAML::Exception& e) {
      throw ConfigError("--set " + key + "=" + value + ": " + e.msg);
    }
  }

  ExperimentConfig c;
  if (root["axes"]) {
    auto axes = read_axes(path, root);
    c = axes.front();
    c.axis_configs = std::move(axes);
  } else {
    c = read_sections(path, root);
  }
  check_axes_together(path, root, c);

  if (overrides.empty()) {
    c.as_run_yaml = original;
  } else {
    YAML::Emitter out;
    out << root;
    c.as_run_yaml = "# " + path + " as run, with command-line overrides applied\n" + std::string(out.c_str()) + "\n";
  }
  c.digest = experiment_digest(root);
  for (auto& a : c.axis_configs) {
    a.as_run_yaml = c.as_run_yaml;
    a.digest = c.digest;
  }
  return c;
}

}  // namespace iterum::config
