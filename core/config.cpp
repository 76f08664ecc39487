#include "core/config.hpp"

#include <sched.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

namespace iterum::config {
namespace {

// Walks one mapping of the YAML tree, remembers which keys were read, and turns
// every problem into "FILE:LINE: KEY: what is wrong".
class Section {
 public:
  // header_line: 0-based line of the key that opens this section, where a missing
  // key is reported (yaml-cpp marks a mapping at its first entry instead).
  Section(const std::string& file, YAML::Node node, std::string path, int header_line = -2)
      : file_(file), node_(std::move(node)), path_(std::move(path)), header_line_(header_line) {}

  [[noreturn]] void fail_at(const YAML::Node& n, const std::string& key, const std::string& what) const {
    std::ostringstream os;
    os << file_;
    const auto mark = n.Mark();
    if (mark.line >= 0) {
      os << ':' << mark.line + 1;
    } else {
      os << " (--set)";
    }
    os << ": " << shown(full(key)) << ": " << what;
    throw ConfigError(os.str());
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    if (!has(key)) fail_missing(key, what);
    fail_at(node_[key], key, what);
  }
  [[noreturn]] void fail_missing(const std::string& key, const std::string& what) const {
    std::ostringstream os;
    os << file_;
    const int line = header_line_ == -2 ? node_.Mark().line : header_line_;
    if (line >= 0) os << ':' << line + 1;
    os << ": " << shown(full(key)) << ": " << what;
    throw ConfigError(os.str());
  }

  bool has(const std::string& key) const { return node_[key].IsDefined() && !node_[key].IsNull(); }

  double number(const std::string& key) { return number_impl(key, nullptr); }
  double number(const std::string& key, double fallback) { return number_impl(key, &fallback); }

  double positive(const std::string& key) {
    const double v = number(key);
    if (!(v > 0.0)) fail(key, "must be positive, got " + scalar_text(key));
    return v;
  }
  double non_negative(const std::string& key, double fallback) {
    const double v = number(key, fallback);
    if (v < 0.0) fail(key, "must be >= 0, got " + scalar_text(key));
    return v;
  }

  long integer(const std::string& key) { return integer_impl(key, nullptr); }
  long integer(const std::string& key, long fallback) { return integer_impl(key, &fallback); }
  // A whole number for an int setting: one beyond int's range saturates, so the caller's
  // range check rejects it rather than seeing it wrapped (trials: 4294967298 is not 2).
  int whole(const std::string& key) { return saturated(integer(key)); }
  int whole(const std::string& key, int fallback) { return saturated(integer(key, fallback)); }

  bool boolean(const std::string& key, bool fallback) {
    used_.insert(key);
    if (!has(key)) return fallback;
    const YAML::Node n = node_[key];
    if (!n.IsScalar()) fail(key, "expected true or false");
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, "expected true or false, got '" + shown(n.Scalar()) + "'");
    }
  }

  std::string text(const std::string& key) { return text_impl(key, nullptr); }
  std::string text(const std::string& key, const std::string& fallback) { return text_impl(key, &fallback); }

  std::string choice(const std::string& key, const std::vector<std::string>& allowed, const std::string* fallback) {
    const std::string v = fallback ? text(key, *fallback) : text(key);
    for (const auto& a : allowed) {
      if (a == v) return v;
    }
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail(key, "'" + shown(v) + "' is not one of: " + list);
  }

  Section child(const std::string& key) {
    used_.insert(key);
    if (!has(key)) fail_missing(key, "required section is missing");
    if (!node_[key].IsMap()) fail(key, "expected a mapping (key: value lines)");
    int line = -1;
    for (const auto& kv : node_) {
      if (kv.first.as<std::string>() == key) line = kv.first.Mark().line;
    }
    return Section(file_, node_[key], full(key), line);
  }
  bool has_child(const std::string& key) const { return has(key); }

  // Call after reading: any key not read is unknown (a typo must not pass silently).
  void done() const {
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!used_.count(k)) fail_at(kv.first, k, "unknown key");
    }
  }

  void mark_used(const std::string& key) { used_.insert(key); }
  YAML::Node node_of(const std::string& key) {
    used_.insert(key);
    if (!has(key)) fail_missing(key, "required value is missing");
    return node_[key];
  }

  // A non-empty list of strings, e.g. [10.0.0.1, 10.0.0.2].
  std::vector<std::string> text_list(const std::string& key) {
    used_.insert(key);
    if (!has(key)) fail_missing(key, "required value is missing");
    const YAML::Node n = node_[key];
    if (!n.IsSequence() || n.size() == 0) fail(key, "expected a list of addresses");
    std::vector<std::string> out;
    for (const auto& e : n) {
      if (!e.IsScalar()) fail(key, "expected a list of addresses");
      out.push_back(e.Scalar());
    }
    return out;
  }

  // A list of exactly `count` numbers, e.g. [0, 1, 0, 0].
  std::vector<double> numbers(const std::string& key, std::size_t count) {
    used_.insert(key);
    if (!has(key)) fail_missing(key, "required value is missing");
    const YAML::Node n = node_[key];
    if (!n.IsSequence() || n.size() != count) fail(key, "expected a list of " + std::to_string(count) + " numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < count; ++i) {
      try {
        out.push_back(n[i].as<double>());
      } catch (const YAML::Exception&) {
        fail(key, "expected a list of " + std::to_string(count) + " numbers");
      }
      if (!std::isfinite(out.back())) fail(key, "must be finite");
    }
    return out;
  }

 private:
  std::string full(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  std::string scalar_text(const std::string& key) const {
    return node_[key].IsScalar() ? shown(node_[key].Scalar()) : std::string("(not a value)");
  }
  // A value as an error message shows it: one line, at most 60 characters.
  static std::string shown(std::string v) {
    for (char& c : v) {
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';  // control characters
    }
    return v.size() > 60 ? v.substr(0, 57) + "..." : v;
  }

  double number_impl(const std::string& key, const double* fallback) {
    used_.insert(key);
    if (!has(key)) {
      if (fallback) return *fallback;
      fail_missing(key, "required value is missing");
    }
    const YAML::Node n = node_[key];
    if (!n.IsScalar()) fail(key, "expected a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a number, got '" + shown(n.Scalar()) + "'");
    }
    if (!std::isfinite(v)) fail(key, "must be finite, got '" + shown(n.Scalar()) + "'");
    return v;
  }

  static int saturated(long v) {
    return static_cast<int>(std::clamp<long>(v, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  }

  long integer_impl(const std::string& key, const long* fallback) {
    const double fb = fallback ? static_cast<double>(*fallback) : 0.0;
    const double v = number_impl(key, fallback ? &fb : nullptr);
    if (std::floor(v) != v || std::abs(v) > 1e15) fail(key, "expected a whole number, got " + scalar_text(key));
    return static_cast<long>(v);
  }

  std::string text_impl(const std::string& key, const std::string* fallback) {
    used_.insert(key);
    if (!has(key)) {
      if (fallback) return *fallback;
      fail_missing(key, "required value is missing");
    }
    if (!node_[key].IsScalar()) fail(key, "expected a single value");
    return node_[key].Scalar();
  }

  const std::string& file_;
  YAML::Node node_;
  std::string path_;
  int header_line_;
  std::set<std::string> used_;
};

// A ripple harmonic: amplitude and either its period or its spatial frequency per mm
// (the thesis quotes 0.0143 /mm, i.e. a 69.93 mm period).
plant::RippleHarmonic read_harmonic(Section& r) {
  plant::RippleHarmonic h;
  h.amplitude_N = r.number("amplitude_N");
  if (r.has("period_m") == r.has("spatial_frequency_per_mm")) {
    r.fail_missing("period_m", "give exactly one of period_m and spatial_frequency_per_mm");
  }
  h.period_m = r.has("period_m") ? r.positive("period_m") : 1e-3 / r.positive("spatial_frequency_per_mm");
  r.mark_used("period_m");
  r.mark_used("spatial_frequency_per_mm");
  h.phase_rad = r.number("phase_rad", 0.0);
  return h;
}

// plant.type: lti: transfer_function {numerator, denominator} or state_space {A, B, C, D}.
void read_lti(Section& s, LtiConfig& lti, double sample_time_s) {
  const bool tf = s.has_child("transfer_function"), ss = s.has_child("state_space"), pz = s.has_child("poles");
  if (tf + ss + pz != 1) s.fail_missing("transfer_function", "give exactly one of transfer_function, state_space and poles");
  auto list = [](Section& sec, const std::string& key) {
    const YAML::Node n = sec.node_of(key);
    if (!n.IsSequence() || n.size() == 0) sec.fail(key, "expected a list of numbers");
    return sec.numbers(key, n.size());
  };
  if (pz) {
    // poles: {gain, list}: gain / prod(s - p); a complex pair as [real, imag] (one member)
    Section t = s.child("poles");
    const double gain = t.number("gain");
    const YAML::Node list = t.node_of("list");
    if (!list.IsSequence() || list.size() == 0) t.fail("list", "expected a list of poles: numbers or [real, imag] pairs");
    std::vector<plant::PolePair> poles;
    for (const auto& p : list) {
      try {
        if (p.IsSequence() && p.size() == 2) {
          poles.push_back({p[0].as<double>(), std::abs(p[1].as<double>())});
        } else {
          poles.push_back({p.as<double>(), 0.0});
        }
      } catch (const YAML::Exception&) {
        t.fail("list", "expected a list of poles: numbers or [real, imag] pairs");
      }
    }
    try {
      lti.model = plant::cascade_state_space(gain, poles);
    } catch (const std::exception& e) {
      t.fail("list", e.what());
    }
    t.done();
    s.mark_used("transfer_function");
    s.mark_used("state_space");
  } else if (tf) {
    Section t = s.child("transfer_function");
    plant::TransferFunction f{list(t, "numerator"), list(t, "denominator")};
    try {
      lti.model = plant::to_state_space(f);
    } catch (const std::exception& e) {
      t.fail("denominator", e.what());
    }
    t.done();
    s.mark_used("state_space");
    s.mark_used("poles");
  } else {
    Section m = s.child("state_space");
    const YAML::Node a = m.node_of("A");
    if (!a.IsSequence() || a.size() == 0) m.fail("A", "expected a square matrix, a list of rows");
    const auto n = static_cast<Eigen::Index>(a.size());
    lti.model.A.resize(n, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!a[static_cast<std::size_t>(i)].IsSequence() || a[static_cast<std::size_t>(i)].size() != static_cast<std::size_t>(n)) {
        m.fail("A", "expected a square matrix, a list of rows");
      }
      for (Eigen::Index j = 0; j < n; ++j) {
        lti.model.A(i, j) = a[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)].as<double>();
      }
    }
    m.mark_used("A");
    const auto b = m.numbers("B", static_cast<std::size_t>(n));
    const auto cc = m.numbers("C", static_cast<std::size_t>(n));
    lti.model.B = Eigen::Map<const Eigen::VectorXd>(b.data(), n);
    lti.model.C = Eigen::Map<const Eigen::RowVectorXd>(cc.data(), n);
    lti.model.D = m.number("D", 0.0);
    m.done();
    s.mark_used("transfer_function");
    s.mark_used("poles");
  }
  lti.input_delay_s = s.non_negative("input_delay_s", 0.0);
  if (s.has("initial_state")) {
    const YAML::Node x0 = s.node_of("initial_state");
    lti.initial_state = s.numbers("initial_state", x0.IsSequence() ? x0.size() : 0);
    if (static_cast<Eigen::Index>(lti.initial_state.size()) != lti.model.A.rows()) {
      s.fail("initial_state", "expected " + std::to_string(lti.model.A.rows()) + " numbers, one per state");
    }
  }
  try {
    plant::LtiPlant probe(lti.model, sample_time_s, plant::LtiPlantOptions{lti.input_delay_s, 0.0, 0, {}, {}});
  } catch (const std::exception& e) {
    s.fail_missing("transfer_function", e.what());
  }
}

bool is_ipv4(const std::string& a) {
  int parts = 0;
  std::size_t i = 0;
  while (i <= a.size()) {
    std::size_t j = a.find('.', i);
    if (j == std::string::npos) j = a.size();
    const std::string p = a.substr(i, j - i);
    if (p.empty() || p.size() > 3 || p.find_first_not_of("0123456789") != std::string::npos || std::stoi(p) > 255) {
      return false;
    }
    ++parts;
    i = j + 1;
  }
  return parts == 4;
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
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
  cur[parts.back()] = YAML::Load(value);
}

}  // namespace

int ExperimentConfig::samples_per_trial() const {
  return static_cast<int>(std::lround(period_s() / sample_time_s)) + 1;
}

double ExperimentConfig::period_s() const {
  if (trajectory.type != TrajectoryType::kMinimumJerk) return trajectory.duration_s;
  return trajectory.return_to_start ? 2.0 * trajectory.move_time_s : trajectory.move_time_s;
}

const char* timing_name(TimingMode m) { return m == TimingMode::kLockstep ? "lockstep" : "realtime"; }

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

bool valid_ours_term(const std::string& t) {
  static const std::regex term(R"(^([A-Za-z0-9_.-]+::)?((e_max|e_rms)@([1-9][0-9]*|last)|[a-z_]+\.json:/[^ ]*)$)");
  return std::regex_match(t, term);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(' ');
  const auto e = s.find_last_not_of(' ');
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

void parse_thesis(Section& top, const std::string& path, ThesisConfig& out) {
  if (!top.has_child("thesis")) {
    top.mark_used("thesis");
    return;
  }
  Section s = top.child("thesis");
  out.chapter = s.whole("chapter");
  if (out.chapter < 2 || out.chapter > 6) s.fail("chapter", "must be between 2 and 6");
  out.section = s.text("section", "");
  const YAML::Node list = s.node_of("figures");
  // An empty list: a baseline that other experiments' figures read (EXPERIMENT::...).
  if (!list.IsSequence()) s.fail("figures", "expected a list of figures (may be empty: [])");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    if (!n.IsMap()) s.fail("figures", "entry " + std::to_string(i + 1) + ": expected a mapping");
    Section f(path, n, "thesis.figures[" + std::to_string(i + 1) + "]", n.Mark().line);
    ThesisFigure t;
    t.label = f.text("label");
    t.source = f.text("source", "");
    t.value = f.number("value");
    t.ours = f.text("ours");
    // A JSON pointer contains '/': split on " / " only.
    const auto sep = t.ours.find(" / ");
    const bool ok = sep != std::string::npos
                        ? valid_ours_term(trim(t.ours.substr(0, sep))) && valid_ours_term(trim(t.ours.substr(sep + 3)))
                        : valid_ours_term(trim(t.ours));
    if (!ok) {
      f.fail("ours", "'" + t.ours + "': expected [EXPERIMENT::](e_max|e_rms)@(N|last) or FILE.json:/pointer, or A / B");
    }
    t.unit = f.text("unit", "");
    const std::string dflt = "value";
    const std::string check = f.choice("check", {"value", "above", "below", "calibrated"}, &dflt);
    t.check = check == "above"        ? ThesisFigure::Check::kAbove
              : check == "below"      ? ThesisFigure::Check::kBelow
              : check == "calibrated" ? ThesisFigure::Check::kCalibrated
                                      : ThesisFigure::Check::kValue;
    t.tolerance = f.number("tolerance", 0.10);
    if (!(t.tolerance > 0.0 && t.tolerance < 1.0)) f.fail("tolerance", "must lie in (0, 1)");
    t.note = f.text("note", "");
    f.done();
    out.figures.push_back(t);
  }
  s.done();
}

// The file's text and its YAML mapping; every problem a ConfigError naming file and line.
YAML::Node load_yaml(const std::string& path, std::string& text) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the config file");
  std::stringstream buf;
  buf << in.rdbuf();
  text = buf.str();
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(path + ":1: (document): the config must be a mapping of sections, e.g. experiment: ...");
  return root;
}

ThesisConfig load_thesis_section(const std::string& path) {
  std::string text;
  YAML::Node root = load_yaml(path, text);
  ThesisConfig t;
  Section top(path, root, "", 0);
  parse_thesis(top, path, t);
  return t;
}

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
  Section top(path, root, "", 0);

  {
    Section s = top.child("experiment");
    c.name = s.text("name");
    const std::string dflt_task = "track";
    const std::string task = s.choice("task", {"track", "identify_ripple", "tune_pid"}, &dflt_task);
    c.task = task == "track" ? Task::kTrack : task == "identify_ripple" ? Task::kIdentifyRipple : Task::kTunePid;
    c.trials = s.whole("trials");
    if (c.trials < 1 || c.trials > 100000) s.fail("trials", "must be between 1 and 100000");
    c.timing = s.choice("timing", {"lockstep", "realtime"}, nullptr) == "lockstep" ? TimingMode::kLockstep
                                                                                     : TimingMode::kRealtime;
    c.sample_time_s = s.positive("sample_time_s");
    const std::string dflt_unit = "um";
    c.output.unit = s.choice("output_unit", {"um", "mm", "m", "1"}, &dflt_unit);
    c.output.scale = c.output.unit == "um" ? 1e6 : c.output.unit == "mm" ? 1e3 : 1.0;
    s.done();
  }
  {
    Section s = top.child("plant");
    const std::string ptype = s.choice("type", {"pmlm", "lti", "lpm"}, nullptr);
    const bool pmlm = ptype == "pmlm";
    c.plant.type = pmlm ? PlantType::kPmlm : ptype == "lti" ? PlantType::kLti : PlantType::kLpm;
    if (c.plant.type == PlantType::kLpm) {
      // (4.14): M x'' = -c x' + k_u u - f_fric(x') - f_ripple(x), Table 4.1's stage
      auto& q = c.plant.lpm;
      q.mass_kg = s.positive("mass_kg");
      q.damping_N_s_per_m = s.non_negative("damping_N_s_per_m", 0.0);
      q.force_gain_N_per_V = s.positive("force_gain_N_per_V");
      q.travel_m = s.positive("travel_m");
      c.plant.travel_m = q.travel_m;
      if (s.has_child("friction")) {
        Section f = s.child("friction");
        q.coulomb_friction_N = f.non_negative("coulomb_N", 0.0);
        q.viscous_friction_N_s_per_m = f.non_negative("viscous_N_s_per_m", 0.0);
        f.done();
      }
      if (s.has_child("ripple")) {
        Section r = s.child("ripple");
        q.ripple_amplitude_N = r.number("amplitude_N");
        q.ripple_period_m = r.positive("period_m");
        r.done();
      } else {
        q.ripple_amplitude_N = 0.0;
      }
    } else if (pmlm) {
      auto& p = c.plant.pmlm;
      p.force_constant_N_per_A = s.positive("force_constant_N_per_A");
      p.resistance_ohm = s.positive("resistance_ohm");
      p.back_emf_V_s_per_m = s.non_negative("back_emf_V_s_per_m", 0.0);
      p.mass_kg = s.positive("mass_kg");
      p.electrical_dynamics = s.boolean("electrical_dynamics", false);
      p.inductance_H = p.electrical_dynamics ? s.positive("inductance_H") : s.non_negative("inductance_H", 0.0);
      c.plant.travel_m = s.positive("travel_m");
      if (s.has_child("friction")) {
        Section f = s.child("friction");
        p.coulomb_friction_N = f.non_negative("coulomb_N", 0.0);
        p.viscous_friction_N_s_per_m = f.non_negative("viscous_N_s_per_m", 0.0);
        f.done();
      }
      s.mark_used("ripple");  // validated per harmonic below
    } else {
      read_lti(s, c.plant.lti, c.sample_time_s);
      c.plant.travel_m = s.number("travel_m", 1e300);  // an abstract output has no travel unless given
    }
    c.plant.substeps = s.whole("substeps", 1);
    if (c.plant.substeps < 1 || c.plant.substeps > 1000) s.fail("substeps", "must be between 1 and 1000");
    if (s.has_child("limits")) {
      Section l = s.child("limits");
      auto& lim = c.plant.limits;
      lim.input_max = l.has("input_max") ? l.positive("input_max") : (l.mark_used("input_max"), 1e300);
      lim.force_N = l.has("force_N") ? l.positive("force_N") : (l.mark_used("force_N"), 1e300);
      if (l.has("force_N") && c.plant.type == PlantType::kLti) l.fail("force_N", "an LTI plant has no drive force");
      if (l.has("end_stops_m")) {
        if (c.plant.type == PlantType::kLti) l.fail("end_stops_m", "an LTI plant has no travel");
        const auto e = l.numbers("end_stops_m", 2);
        if (!(e[0] < e[1])) l.fail("end_stops_m", "expected [low, high] with low < high");
        lim.end_stops = true;
        lim.end_stop_low_m = e[0];
        lim.end_stop_high_m = e[1];
      } else {
        l.mark_used("end_stops_m");
      }
      l.done();
      c.plant.pmlm.max_force_N = lim.force_N;
      if (lim.force_N < 1e300) {
        c.plant.lpm.limit_output_force = true;
        c.plant.lpm.max_output_force_N = lim.force_N;
      }
    } else {
      s.mark_used("limits");
    }
    if (c.plant.type != PlantType::kLti && s.has_child("initial_state")) {
      Section i = s.child("initial_state");
      c.plant.initial_state.position_m = i.number("position_m", 0.0);
      c.plant.initial_state.velocity_m_s = i.number("velocity_m_s", 0.0);
      i.done();
    }
    auto disturbance = [&s](const std::string& key, Disturbance& d) {
      if (!s.has_child(key)) return;
      Section x = s.child(key);  // amplitude sin(frequency_rad_s t)
      d.amplitude = x.number("amplitude");
      d.frequency_rad_s = x.number("frequency_rad_s");
      x.done();
    };
    disturbance("output_disturbance", c.plant.output_disturbance);
    disturbance("input_disturbance", c.plant.input_disturbance);
    if (s.has_child("initial_state_error")) {
      Section e = s.child("initial_state_error");
      c.plant.initial_state_error.std_dev_m = e.non_negative("std_dev", 0.0);
      const long seed = e.integer("seed", 1);
      if (seed < 0) e.fail("seed", "must be >= 0");
      c.plant.initial_state_error.seed = static_cast<std::uint64_t>(seed);
      e.done();
    }
    c.plant.reset_between_trials = s.boolean("reset_between_trials", true);
    if (s.has_child("measurement_noise")) {
      Section n = s.child("measurement_noise");
      c.plant.noise.std_dev_m = n.non_negative("std_dev_m", 0.0);
      c.plant.noise.resolution_m = n.non_negative("resolution_m", 0.0);
      const long seed = n.integer("seed", 1);
      if (seed < 0) n.fail("seed", "must be >= 0");
      c.plant.noise.seed = static_cast<std::uint64_t>(seed);
      n.done();
    }
    s.done();
  }
  if (c.plant.type == PlantType::kPmlm) {
    // The ripple is a list of harmonics: [{amplitude_N, period_m, phase_rad}, ...].
    Section plant(path, root["plant"], "plant");
    if (plant.has("ripple")) {
      const YAML::Node list = root["plant"]["ripple"];
      auto& p = c.plant.pmlm;
      if (list.IsMap()) {
        Section r(path, list, "plant.ripple");
        p.ripple[0] = read_harmonic(r);
        p.ripple_harmonics = 1;
        r.done();
      } else if (list.IsSequence()) {
        if (list.size() > plant::PmlmParameters::kMaxRippleHarmonics) {
          plant.fail("ripple", "at most " + std::to_string(plant::PmlmParameters::kMaxRippleHarmonics) +
                                   " harmonics are supported");
        }
        for (std::size_t i = 0; i < list.size(); ++i) {
          Section r(path, list[i], "plant.ripple[" + std::to_string(i) + "]");
          if (!list[i].IsMap()) r.fail_at(list[i], "", "expected {amplitude_N, period_m}");
          p.ripple[i] = read_harmonic(r);
          r.done();
        }
        p.ripple_harmonics = list.size();
      } else {
        plant.fail("ripple", "expected a harmonic {amplitude_N, period_m} or a list of them");
      }
    }
  }
  {
    Section s = top.child("controller");
    auto& ctl = c.controller;
    ctl.feedback = s.choice("type", {"pid", "none"}, nullptr) == "pid";
    if (ctl.feedback) {
      ctl.gains.kp_V_per_um = s.number("kp_V_per_um");  // required; ki and kd default to 0
      if (ctl.gains.kp_V_per_um < 0) s.fail("kp_V_per_um", "must be >= 0");
      ctl.gains.ki_V_per_um_s = s.non_negative("ki_V_per_um_s", 0.0);
      ctl.gains.kd_V_s_per_um = s.non_negative("kd_V_s_per_um", 0.0);
    }
    if (s.has_child("feedforward")) {
      Section f = s.child("feedforward");
      const std::string type = f.choice("type", {"none", "inverse_model", "adaptive_ripple"}, nullptr);
      if (type == "inverse_model") {
        ctl.feedforward = FeedforwardType::kInverseModel;
        ctl.feedforward_model.a_per_s = f.number("a_per_s");
        ctl.feedforward_model.b_m_per_V_s2 = f.number("b_m_per_V_s2");
        if (ctl.feedforward_model.b_m_per_V_s2 == 0.0) f.fail("b_m_per_V_s2", "must not be zero");
      } else if (type == "adaptive_ripple") {
        ctl.feedforward = FeedforwardType::kAdaptiveRipple;
        auto& a = ctl.adaptive;
        a.sample_time_s = c.sample_time_s;
        double per_mm = 0.0;
        if (f.has("ripple_frequency_per_mm") == f.has("ripple_frequency_from")) {
          f.fail_missing("ripple_frequency_per_mm", "give exactly one of ripple_frequency_per_mm and ripple_frequency_from");
        }
        if (f.has("ripple_frequency_per_mm")) {
          per_mm = f.positive("ripple_frequency_per_mm");
          f.mark_used("ripple_frequency_from");
        } else {
          // The dominant frequency an identification run found (identification.json),
          // relative to this config file.
          std::filesystem::path from = f.text("ripple_frequency_from");
          f.mark_used("ripple_frequency_per_mm");
          if (from.is_relative()) from = std::filesystem::path(path).parent_path() / from;
          std::ifstream js(from);
          if (!js) f.fail("ripple_frequency_from", "cannot open " + from.string());
          try {
            per_mm = nlohmann::json::parse(js).at("dominant_frequency_per_mm").get<double>();
          } catch (const std::exception&) {
            f.fail("ripple_frequency_from", from.string() + " has no dominant_frequency_per_mm (not an identification.json?)");
          }
          if (!(per_mm > 0)) f.fail("ripple_frequency_from", "identified frequency is not positive");
        }
        a.ripple_spatial_frequency_per_m = learning::spatial_frequency_per_m_from_per_mm(per_mm);
        if (f.has_child("filter")) {
          Section h = f.child("filter");
          a.filter.w0_per_s2 = h.positive("w0_per_s2");
          a.filter.c1_per_s = h.positive("c1_per_s");
          h.done();
        }
        if (f.has("initial_estimate")) {
          const auto v = f.numbers("initial_estimate", 4);
          a.initial_estimate << v[0], v[1], v[2], v[3];
        }
        a.initial_covariance = f.positive("initial_covariance") * Eigen::Matrix4d::Identity();
        a.min_gain_estimate_m_per_V_s2 = f.number("min_gain_estimate", a.min_gain_estimate_m_per_V_s2);
        if (!(a.min_gain_estimate_m_per_V_s2 > 0)) f.fail("min_gain_estimate", "must be positive: b-hat divides (2.18)");
        if (a.initial_estimate(1) < a.min_gain_estimate_m_per_V_s2) {
          f.fail("initial_estimate", "b-hat(0) is below min_gain_estimate");
        }
        ctl.publish_estimates_every = f.whole("publish_every", ctl.publish_estimates_every);
        if (ctl.publish_estimates_every < 1) f.fail("publish_every", "must be >= 1");
      }
      f.done();
    }
    s.done();
  }
  {
    Section s = top.child("trajectory");
    auto& t = c.trajectory;
    const std::string ttype = s.choice("type", {"minimum_jerk", "constant_velocity", "sinusoid", "step"}, nullptr);
    const bool jerk = ttype == "minimum_jerk";
    t.type = jerk ? TrajectoryType::kMinimumJerk
             : ttype == "sinusoid" ? TrajectoryType::kSinusoid
             : ttype == "step"     ? TrajectoryType::kStep
                                   : TrajectoryType::kConstantVelocity;
    t.start_m = s.number("start_m", 0.0);
    std::string extent_key;
    double extent = 0.0;
    if (jerk) {
      t.distance_m = s.number("distance_m");
      t.move_time_s = s.positive("move_time_s");
      t.return_to_start = s.boolean("return_to_start", true);
      extent_key = "distance_m";
      extent = t.distance_m;
    } else if (t.type == TrajectoryType::kConstantVelocity) {
      t.velocity_m_s = s.number("velocity_m_s");
      if (t.velocity_m_s == 0.0) s.fail("velocity_m_s", "must not be zero");
      t.duration_s = s.positive("duration_s");
      extent_key = "duration_s";
      extent = t.velocity_m_s * t.duration_s;
    } else if (t.type == TrajectoryType::kSinusoid) {
      t.amplitude = s.number("amplitude");  // start_m is the offset
      t.duration_s = s.positive("period_s");
      t.phase_rad = s.number("phase_rad", 0.0);
      extent_key = "amplitude";
    } else {
      t.amplitude = s.number("amplitude");  // the step's size
      t.step_time_s = s.non_negative("step_time_s", 0.0);
      t.duration_s = s.positive("duration_s");
      extent_key = "amplitude";
      extent = t.amplitude;
    }
    double lo = std::min(t.start_m, t.start_m + extent);
    double hi = std::max(t.start_m, t.start_m + extent);
    if (t.type == TrajectoryType::kSinusoid) {
      lo = t.start_m - std::abs(t.amplitude);
      hi = t.start_m + std::abs(t.amplitude);
    }
    if ((lo < 0.0 && c.plant.type == PlantType::kPmlm) || hi > c.plant.travel_m) {
      std::ostringstream os;
      os << "the move from " << t.start_m << " m over " << extent
         << " m leaves the plant's travel [0, " << c.plant.travel_m << "] m (plant.travel_m)";
      s.fail(s.has(extent_key) ? extent_key : "start_m", os.str());
    }
    const auto& lim = c.plant.limits;
    if (lim.end_stops && (lo <= lim.end_stop_low_m || hi >= lim.end_stop_high_m)) {
      std::ostringstream os;
      os << "the move [" << lo << ", " << hi << "] m reaches the end stops [" << lim.end_stop_low_m << ", "
         << lim.end_stop_high_m << "] m (plant.limits.end_stops_m)";
      s.fail(s.has(extent_key) ? extent_key : "start_m", os.str());
    }
    const std::string period_key = jerk ? "move_time_s" : t.type == TrajectoryType::kSinusoid ? "period_s" : "duration_s";
    if (t.type == TrajectoryType::kStep && t.step_time_s >= t.duration_s) s.fail("step_time_s", "must lie within the trial");
    if (c.period_s() / c.sample_time_s > 5e6) s.fail(period_key, "more than 5 million samples per trial");
    if (c.period_s() / c.sample_time_s < 2) s.fail(period_key, "a trial must span at least two samples");
    s.done();
  }
  if (top.has_child("tuning") || c.task == Task::kTunePid) {
    Section s = top.child("tuning");
    auto& t = c.tuning;
    t.ilc_trials = s.whole("ilc_trials");
    if (t.ilc_trials < 1 || t.ilc_trials != c.trials - TuningConfig::kValidationTrials) {  // no overflow
      s.fail("ilc_trials", "experiment.trials must be ilc_trials + 3 (the tuned PID alone, then PID1 and the tuned "
                           "PID on the step sequence)");
    }
    const YAML::Node steps = s.node_of("steps_m");
    t.steps_m = s.numbers("steps_m", steps.IsSequence() ? steps.size() : 0);
    if (t.steps_m.empty()) s.fail("steps_m", "expected a list of set-points");
    for (double v : t.steps_m) {
      if (v < 0 || v > c.plant.travel_m) s.fail("steps_m", "a set-point leaves the plant's travel");
    }
    t.step_hold_s = s.positive("step_hold_s");
    if (s.has("fit_window_s")) {
      const auto w = s.numbers("fit_window_s", 2);
      if (!(w[0] >= 0 && w[1] > w[0] && w[1] <= c.period_s())) s.fail("fit_window_s", "expected [from, to] within the trial");
      t.fit_from_s = w[0];
      t.fit_to_s = w[1];
    }
    s.done();
  }
  if (top.has_child("identification") || c.task == Task::kIdentifyRipple) {
    Section s = top.child("identification");
    auto& id = c.identification;
    id.spacing_m = s.number("spacing_m", id.spacing_m);
    if (!(id.spacing_m > 0)) s.fail("spacing_m", "must be positive");
    id.settle_s = s.non_negative("settle_s", id.settle_s);
    if (id.settle_s >= c.period_s()) s.fail("settle_s", "leaves nothing of the trial to analyse");
    id.peaks = s.whole("peaks", id.peaks);
    if (id.peaks < 1 || id.peaks > 20) s.fail("peaks", "must be between 1 and 20");
    id.zero_pad_factor = s.whole("zero_pad_factor", id.zero_pad_factor);
    if (id.zero_pad_factor < 1 || id.zero_pad_factor > 64) s.fail("zero_pad_factor", "must be between 1 and 64");
    if (c.task == Task::kIdentifyRipple && c.trajectory.type != TrajectoryType::kConstantVelocity) {
      s.fail_missing("spacing_m", "identify_ripple needs a constant_velocity trajectory (section 2.3)");
    }
    s.done();
  }
  {
    Section s = top.child("learning");
    if (s.has_child("guard")) {
      Section g = s.child("guard");
      c.learning.guard.max_error_growth = g.number("max_error_growth", c.learning.guard.max_error_growth);
      if (!(c.learning.guard.max_error_growth > 1.0)) g.fail("max_error_growth", "must be above 1");
      g.done();
    } else {
      s.mark_used("guard");
    }
    const std::string law =
        s.choice("law", {"none", "p_type_ilc", "rbf", "rbf_ilc", "repetitive_control", "predictive_ilc"}, nullptr);
    auto& l = c.learning;
    l.law = law == "none" ? LearningLaw::kNone
            : law == "p_type_ilc" ? LearningLaw::kPTypeIlc
            : law == "rbf" ? LearningLaw::kRbf
            : law == "rbf_ilc" ? LearningLaw::kRbfIlc
            : law == "repetitive_control" ? LearningLaw::kRepetitiveControl
                                          : LearningLaw::kPredictiveIlc;
    if (l.has_ilc()) {
      l.gain = s.number("gain");
      l.shift_steps = s.whole("shift_steps", 1);
      if (l.shift_steps < 0) s.fail("shift_steps", "must be >= 0");
      const std::string dflt_target = "reference";
      l.target = s.choice("target", {"reference", "feedforward"}, &dflt_target) == "reference"
                     ? LearningTarget::kReference
                     : LearningTarget::kFeedforward;
    }
    if (c.task == Task::kTunePid && (l.law != LearningLaw::kPTypeIlc || l.target != LearningTarget::kReference)) {
      s.fail("law", "task tune_pid needs the P-type ILC on the reference (chapter 4's phase 1)");
    }
    if (l.law == LearningLaw::kPredictiveIlc) {
      l.target = LearningTarget::kFeedforward;
      if (c.plant.type != PlantType::kLti) s.fail("law", "predictive ILC needs an LTI plant (plant.type: lti)");
      Section r = s.child("predictive");
      auto& pr = l.predictive;
      pr.horizon = r.whole("horizon");
      if (pr.horizon < 1) r.fail("horizon", "must be >= 1");
      pr.gamma = r.positive("gamma");
      const std::string dflt_solver = "dense";
      pr.riccati = r.choice("solver", {"dense", "riccati"}, &dflt_solver) == "riccati";
      pr.observer_gain = r.non_negative("observer_gain", 0.0);
      if (r.has_child("nominal_model")) {
        Section m = r.child("nominal_model");
        read_lti(m, pr.nominal, c.sample_time_s);
        m.done();
      } else {
        pr.nominal = c.plant.lti;  // the exact model
      }
      r.done();
    }
    if (l.law == LearningLaw::kRepetitiveControl) {
      l.target = LearningTarget::kFeedforward;
      Section r = s.child("repetitive");
      l.rc.gain = r.number("gain");
      l.rc.usual = r.boolean("usual", false);
      if (!l.rc.usual) l.rc.assumed_delay_s = r.non_negative("assumed_delay_s", 0.0);
      if (!l.rc.usual && l.rc.assumed_delay_s >= c.period_s()) {
        r.fail("assumed_delay_s", "must be shorter than the period (N-bar = T - N >= 0)");
      }
      l.rc.initial_input_is_reference = r.choice("initial_input", {"zero", "reference"}, nullptr) == "reference";
      r.done();
      if (c.plant.reset_between_trials) {
        s.fail("law", "repetitive control runs without reset between periods: set plant.reset_between_trials: false");
      }
      if (c.timing != TimingMode::kLockstep) {
        s.fail("law", "(5.3) reads the two previous periods at each boundary: repetitive control needs timing: lockstep");
      }
    }
    if (l.has_rbf()) {
      Section r = s.child("rbf");
      l.rbf.centres = r.whole("centres");
      if (l.rbf.centres < 2 || l.rbf.centres > 100000) r.fail("centres", "must be between 2 and 100000");
      l.rbf.spread_s = r.positive("spread_s");
      l.rbf.gain = r.number("gain");
      if (!(l.rbf.gain > 0.0 && l.rbf.gain < 1.0)) r.fail("gain", "must lie in (0, 1), as (3.6) requires");
      r.done();
    }
    s.done();
  }
  if (top.has_child("supervisor")) {
    Section s = top.child("supervisor");
    c.supervisor.artificial_delay_s = s.non_negative("artificial_delay_s", 0.0);
    s.done();
  }
  if (top.has_child("dds")) {
    Section s = top.child("dds");
    c.dds.domain_id = s.whole("domain_id", 0);
    if (c.dds.domain_id < 0 || c.dds.domain_id > 232) s.fail("domain_id", "must be between 0 and 232");
    const std::string dflt_transport = "shm_udp";
    c.dds.transport = s.choice("transport", {"shm_udp", "udp"}, &dflt_transport) == "udp"
                          ? Transport::kUdp
                          : Transport::kSharedMemoryAndUdp;
    c.dds.stall_timeout_s = s.number("stall_timeout_s", c.dds.stall_timeout_s);
    if (!(c.dds.stall_timeout_s > 0)) s.fail("stall_timeout_s", "must be positive");
    c.dds.trial_timeout_s = s.number("trial_timeout_s", c.dds.trial_timeout_s);
    if (!(c.dds.trial_timeout_s > 0)) s.fail("trial_timeout_s", "must be positive");
    c.dds.controller_resume_s = s.non_negative("controller_resume_s", 0.0);
    c.dds.profiles_file = s.text("profiles_file", "");
    c.dds.participant_id = s.whole("participant_id", -1);
    if (c.dds.participant_id < -1 || c.dds.participant_id > 119) s.fail("participant_id", "must be -1 (automatic) or 0-119");
    if (s.has("interfaces")) {
      c.dds.interfaces = s.text_list("interfaces");
      for (const auto& a : c.dds.interfaces) {
        if (!is_ipv4(a)) s.fail("interfaces", "'" + a + "' is not an IPv4 address");
      }
    } else {
      s.mark_used("interfaces");
    }
    const std::string dflt_discovery = "multicast";
    const std::string disc = s.choice("discovery", {"multicast", "unicast", "server"}, &dflt_discovery);
    c.dds.discovery = disc == "unicast" ? Discovery::kUnicast : disc == "server" ? Discovery::kServer : Discovery::kMulticast;
    if (c.dds.discovery == Discovery::kUnicast) {
      c.dds.peers = s.text_list("peers");
      for (const auto& a : c.dds.peers) {
        if (!is_ipv4(a)) s.fail("peers", "'" + a + "' is not an IPv4 address");
      }
    } else {
      s.mark_used("peers");
    }
    if (c.dds.discovery == Discovery::kServer) {
      Section d = s.child("server");
      c.dds.server_address = d.text("address");
      if (!is_ipv4(c.dds.server_address)) d.fail("address", "'" + c.dds.server_address + "' is not an IPv4 address");
      c.dds.server_port = d.whole("port", 11811);
      if (c.dds.server_port < 1 || c.dds.server_port > 65535) d.fail("port", "must be between 1 and 65535");
      c.dds.server_id = d.whole("id", 0);
      if (c.dds.server_id < 0 || c.dds.server_id > 255) d.fail("id", "must be between 0 and 255");
      d.done();
    } else {
      s.mark_used("server");
    }
    if (s.has_child("security")) {
      Section d = s.child("security");
      c.dds.security.enabled = d.boolean("enabled", true);
      c.dds.security.pki_dir = d.text("pki_dir");
      if (c.dds.security.enabled) {
        namespace fs = std::filesystem;
        fs::path dir(c.dds.security.pki_dir);
        if (dir.is_relative()) dir = fs::path(path).parent_path() / dir;
        if (!fs::is_directory(dir)) {
          d.fail("pki_dir", "'" + c.dds.security.pki_dir + "' is not a directory (scripts/make-demo-pki DIR creates one)");
        }
        c.dds.security.pki_dir = fs::absolute(dir).lexically_normal().string();
      }
      d.done();
    } else {
      s.mark_used("security");
    }
    s.done();
  }
  if (top.has_child("realtime")) {
    Section s = top.child("realtime");
    c.realtime.fifo_priority = s.whole("fifo_priority", c.realtime.fifo_priority);
    if (c.realtime.fifo_priority < 1 || c.realtime.fifo_priority > 98) s.fail("fifo_priority", "must be between 1 and 98");
    c.realtime.keep_cpus_awake = s.boolean("keep_cpus_awake", c.realtime.keep_cpus_awake);
    c.realtime.servo_cpu = s.whole("servo_cpu", c.realtime.servo_cpu);
    if (c.realtime.servo_cpu < -1 || c.realtime.servo_cpu >= CPU_SETSIZE) {
      s.fail("servo_cpu", "must be -1 (any CPU) or a CPU number, 0 to " + std::to_string(CPU_SETSIZE - 1));
    }
    c.realtime.servo_receive_port = s.whole("servo_receive_port", c.realtime.servo_receive_port);
    if (c.realtime.servo_receive_port != -1 &&
        (c.realtime.servo_receive_port < 1024 || c.realtime.servo_receive_port > 65534)) {
      s.fail("servo_receive_port", "must be -1 (off) or a UDP port from 1024 to 65534 (the controller takes the next)");
    }
    if (c.realtime.servo_receive_port != -1 && c.dds.interfaces.empty()) {
      s.fail("servo_receive_port", "needs dds.interfaces: the servo readers listen on its first address");
    }
    s.done();
  }
  parse_thesis(top, path, c.thesis);
  top.done();

  if (overrides.empty()) {
    c.as_run_yaml = original;
  } else {
    YAML::Emitter out;
    out << root;
    c.as_run_yaml = "# " + path + " as run, with command-line overrides applied\n" + std::string(out.c_str()) + "\n";
  }
  // The experiment's digest: everything but the deployment (dds, realtime) sections, as
  // parsed, so hosts may differ in interfaces, peers, timeouts and scheduling but never in
  // the experiment.
  YAML::Node experiment = YAML::Clone(root);
  experiment.remove("dds");
  experiment.remove("realtime");
  experiment.remove("thesis");
  YAML::Emitter canonical;
  canonical << experiment;
  c.digest = fnv1a(canonical.c_str());
  return c;
}

}  // namespace iterum::config
