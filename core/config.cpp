// load_config: the file, the --set overrides, the sections (core/config_*.cpp, each
// declared with its reader), the files the config names, the digest.
#include "core/config.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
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
const SectionSpec& config_spec() {
  using namespace schema;
  static const SectionSpec spec{
      "one experiment",
      {
          section("experiment", experiment_spec(), "the experiment").if_absent(""),
          section("plant", plant_spec(), "the plant").if_absent(""),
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
  c.source_file = path;
  Section top(path, root, "", sections::config_spec(), 0);
  sections::read_experiment(top, c);
  sections::read_plant(top, c);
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

  if (overrides.empty()) {
    c.as_run_yaml = original;
  } else {
    YAML::Emitter out;
    out << root;
    c.as_run_yaml = "# " + path + " as run, with command-line overrides applied\n" + std::string(out.c_str()) + "\n";
  }
  c.digest = experiment_digest(root);
  return c;
}

}  // namespace iterum::config
