// The config schema (core/schema.hpp, declared per section in core/config_*.cpp): its
// machinery, and that it is the list of keys: every key a shipped config uses is declared
// with a description, and every declared key is accepted by the loader.
#include "core/schema.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <cstdio>
#include <map>
#include <regex>
#include <sstream>

#include "core/config_sections.hpp"
#include "test_util.hpp"

using namespace iterum::config;
using namespace iterum::test;

namespace {

std::map<std::string, YAML::Node> shipped_configs() {
  std::map<std::string, YAML::Node> out;
  for (const auto& e : std::filesystem::directory_iterator(source_dir() + "/configs")) {
    out[e.path().filename().string()] = YAML::LoadFile(e.path().string());
  }
  // The examples' configs: the ones shipped with plant.type external.
  out["drive.yaml"] = YAML::LoadFile(source_dir() + "/examples/cyclone_drive/drive.yaml");
  out["external_drive.yaml"] = YAML::LoadFile(source_dir() + "/examples/external_drive.yaml");
  return out;
}

// Walks a YAML mapping alongside its SectionSpec; every key must be declared and described.
void expect_declared(const YAML::Node& map, const schema::SectionSpec& spec, const std::string& path,
                     const std::string& file, std::set<std::string>& seen) {
  for (const auto& kv : map) {
    const std::string name = kv.first.as<std::string>();
    const std::string key_path = path.empty() ? name : path + "." + name;
    const schema::Key* k = spec.find(name);
    if (!k) {
      ADD_FAILURE() << file << ": " << key_path << " is not in the schema";
      continue;
    }
    seen.insert(key_path);
    EXPECT_FALSE(k->description.empty()) << key_path;
    EXPECT_FALSE(k->type.empty()) << key_path;
    if (!k->section) continue;
    const std::string inner = k->is_list ? key_path + "[]" : key_path;
    // An axis' override holds keys of the top-level section of its name.
    const schema::Key* top = path == "axes[]" ? sections::config_spec().find(name) : nullptr;
    if (kv.second.IsMap() && top && top->section) {
      expect_declared(kv.second, *top->section, inner, file, seen);
      continue;
    }
    if (kv.second.IsMap()) expect_declared(kv.second, *k->section, inner, file, seen);
    if (kv.second.IsSequence()) {
      for (const auto& e : kv.second) {
        if (e.IsMap()) expect_declared(e, *k->section, inner, file, seen);
      }
    }
  }
}

// The key at a dotted path of the schema ("plant.ripple[].period_m").
const schema::Key* key_at(const std::string& path) {
  for (const auto& r : schema::rows(sections::config_spec())) {
    if (r.path == path) return r.key;
  }
  return nullptr;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string p; std::getline(in, p, sep);) out.push_back(p);
  return out;
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(' ');
  return b == std::string::npos ? "" : s.substr(b, s.find_last_not_of(' ') - b + 1);
}

// The node at a dotted path; a "[]" step takes a list's first entry (or a lone mapping).
// Const access only: a non-const operator[] would add the key it looks for.
YAML::Node node_at(const YAML::Node& cur, const std::vector<std::string>& parts, std::size_t i) {
  if (i == parts.size()) return cur;
  std::string part = parts[i];
  const bool list = part.size() > 2 && part.compare(part.size() - 2, 2, "[]") == 0;
  if (list) part.resize(part.size() - 2);
  if (!cur.IsMap() || !cur[part]) return YAML::Node();
  const YAML::Node next = cur[part];
  if (list && next.IsSequence()) return next.size() == 0 ? YAML::Node() : node_at(next[0], parts, i + 1);
  return node_at(next, parts, i + 1);
}
YAML::Node node_at(const YAML::Node& root, const std::string& path) { return node_at(root, split(path, '.'), 0); }
bool present(const YAML::Node& root, const std::string& path) {
  const YAML::Node n = node_at(root, path);
  return n.IsDefined() && !n.IsNull();
}

// A value the key accepts on its own: its default, or one of its kind.
YAML::Node example(const schema::Key& k) {
  if (const auto* d = std::get_if<double>(&k.fallback)) return YAML::Node(*d);
  if (const auto* b = std::get_if<bool>(&k.fallback)) return YAML::Node(*b);
  if (const auto* t = std::get_if<std::string>(&k.fallback)) return YAML::Node(*t);
  if (!k.choices.empty()) return YAML::Node(k.choices.front());
  if (k.section) {
    YAML::Node m(YAML::NodeType::Map);
    for (const auto& inner : k.section->keys) {
      if (inner.required()) m[inner.name] = example(inner);
    }
    if (!k.is_list) return m;
    YAML::Node list(YAML::NodeType::Sequence);
    list.push_back(m);
    return list;
  }
  if (k.type.find("IPv4") != std::string::npos) return YAML::Load(k.type.rfind("list", 0) == 0 ? "[127.0.0.1]" : "127.0.0.1");
  if (k.type == "directory") return YAML::Node(".");
  if (k.type.find("term") != std::string::npos) return YAML::Node("e_max@1");
  if (k.type.find("[from, to]") != std::string::npos) return YAML::Load("[0.1, 0.2]");
  if (k.type.find("[low, high]") != std::string::npos) return YAML::Load("[-10, 10]");
  if (k.type.find("[a b A1 A2]") != std::string::npos) return YAML::Load("[0, 1, 0, 0]");
  if (k.type == "list of lists") return YAML::Load("[[-1]]");
  if (k.name == "denominator") return YAML::Load("[1, 1]");  // 1 / (s + 1): a dynamic model, not a static gain
  if (k.type.rfind("list", 0) == 0) return YAML::Load("[1]");
  if (k.type == "text") return YAML::Node("x");
  return YAML::Node(2);
}

// Every "PATH: V1, V2" condition along a key's path (its own and its sections').
std::vector<std::pair<std::string, std::vector<std::string>>> conditions(const std::string& path) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  std::string prefix;
  for (const auto& part : split(path, '.')) {
    prefix = prefix.empty() ? part : prefix + "." + part;
    const schema::Key* k = key_at(prefix);
    if (!k || k->when.empty()) continue;
    const auto colon = k->when.find(':');
    std::vector<std::string> values;
    for (const auto& v : split(k->when.substr(colon + 1), ',')) values.push_back(trimmed(v));
    out.emplace_back(k->when.substr(0, colon), values);
  }
  return out;
}

// A condition's value in a config: as written, or the declared default.
std::string value_in(const YAML::Node& root, const std::string& path) {
  const YAML::Node n = node_at(root, path);
  if (n && n.IsScalar()) return n.Scalar();
  const schema::Key* k = key_at(path);
  if (k && std::holds_alternative<bool>(k->fallback)) return std::get<bool>(k->fallback) ? "true" : "false";
  if (k && std::holds_alternative<std::string>(k->fallback)) return std::get<std::string>(k->fallback);
  return "";
}

// Puts `value` at a dotted path, creating the sections on the way with their required keys.
void put(YAML::Node root, const std::string& path, const YAML::Node& value) {
  YAML::Node cur = root;
  std::string prefix;
  const auto parts = split(path, '.');
  for (std::size_t i = 0; i < parts.size(); ++i) {
    std::string part = parts[i];
    const bool list = part.size() > 2 && part.compare(part.size() - 2, 2, "[]") == 0;
    if (list) part.resize(part.size() - 2);
    prefix = prefix.empty() ? parts[i] : prefix + "." + parts[i];
    if (i + 1 == parts.size()) {
      cur[part] = value;
      return;
    }
    if (!cur[part] || cur[part].IsNull() || (!cur[part].IsMap() && !cur[part].IsSequence())) {
      cur[part] = example(*key_at(list ? prefix.substr(0, prefix.size() - 2) : prefix));
    }
    YAML::Node next = cur[part];
    if (next.IsSequence()) next.reset(next[0]);
    cur.reset(next);
  }
}

}  // namespace

TEST(Schema, ReadsByTheDeclarationsAndNamesFileLineAndKey) {
  using namespace schema;
  const SectionSpec spec{"a test section",
                         {number("gain", 0.5, "", "a gain", positive()), whole("count", std::nullopt, "", "a count",
                                                                                between(1, 9)),
                          flag("on", true, "a switch")}};
  const std::string file = "t.yaml";
  {
    Section s(file, YAML::Load("count: 3\n"), "sec", spec, 0);
    EXPECT_DOUBLE_EQ(s.number("gain"), 0.5);  // the declared default
    EXPECT_EQ(s.whole("count"), 3);
    EXPECT_TRUE(s.boolean("on"));
    EXPECT_NO_THROW(s.done());
    EXPECT_THROW(s.number("gian"), std::logic_error);  // read but not declared: a programming error
  }
  auto error = [&](const std::string& yaml, const std::function<void(Section&)>& read) {
    Section s(file, YAML::Load(yaml), "sec", spec, 0);
    try {
      read(s);
      s.done();
    } catch (const iterum::config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("gain: -1\n", [](Section& s) { s.number("gain"); }), "t.yaml:1: sec.gain: must be positive, got -1");
  EXPECT_EQ(error("a: 1\ncount: 10\n", [](Section& s) { s.whole("count"); }), "t.yaml:2: sec.count: must be between 1 and 9");
  EXPECT_EQ(error("a: 1\n", [](Section& s) { s.whole("count"); }), "t.yaml:1: sec.count: required value is missing");
  EXPECT_EQ(error("count: 2\nx: 1\n", [](Section& s) { s.whole("count"); }), "t.yaml:2: sec.x: unknown key");
  EXPECT_EQ(shown_number(1e-4), "0.0001");
  EXPECT_EQ(shown_number(1e300), "1e+300");
  EXPECT_EQ(shown_number(0.15), "0.15");
}

TEST(Schema, ReferenceListsEveryKeyWithTypeDefaultAndDescription) {
  const std::string ref = schema_reference();
  EXPECT_EQ(ref.rfind("| key | type | default | unit | description | constraint | read when |\n", 0), 0u);
  const auto rows = schema::rows(sections::config_spec());
  EXPECT_GT(rows.size(), 100u);
  std::set<std::string> paths;
  for (const auto& r : rows) {
    EXPECT_TRUE(paths.insert(r.path).second) << r.path << " declared twice";
    EXPECT_FALSE(r.key->description.empty()) << r.path;
    EXPECT_NE(ref.find("| " + r.path + " | "), std::string::npos) << r.path;
  }
  EXPECT_NE(ref.find("| controller.kp_V_per_um | number | required | V/um | proportional gain"), std::string::npos);
  EXPECT_NE(ref.find("| experiment.trials | whole number | required |  |"), std::string::npos);
  EXPECT_NE(ref.find("| dds.stall_timeout_s | number | 10 | s |"), std::string::npos);
  EXPECT_NE(ref.find("| thesis.figures[].ours |"), std::string::npos);
}

TEST(Schema, ListsEveryKeyOfEveryShippedConfig) {
  std::set<std::string> seen;
  for (const auto& [file, root] : shipped_configs()) expect_declared(root, sections::config_spec(), "", file, seen);
  EXPECT_GT(seen.size(), 80u);
}

TEST(Schema, EveryDeclaredKeyIsAcceptedByTheLoader) {
  const auto configs = shipped_configs();
  const std::string dir = scratch_dir("schema");
  std::filesystem::create_directories(dir);
  int loaded = 0, total = 0;
  std::string refused;  // keys whose variant fails on its example value or an excluded sibling
  for (const auto& r : schema::rows(sections::config_spec())) {
    const auto conds = conditions(r.path);
    // A shipped config in which the key is read: its conditions hold there; one that has
    // the key's section is preferred.
    std::string base;
    int best = -1;
    for (const auto& [file, root] : configs) {
      bool holds = true;
      for (const auto& [path, values] : conds) {
        holds = holds && std::find(values.begin(), values.end(), value_in(root, path)) != values.end();
      }
      if (!holds) continue;
      const auto dot = r.path.rfind('.');
      const int score = present(root, r.path) ? 2 : dot != std::string::npos && present(root, r.path.substr(0, dot)) ? 1 : 0;
      if (score > best) best = score, base = file;
    }
    YAML::Node root = YAML::Clone(configs.at(base.empty() ? "ch3_ilc_pmlm.yaml" : base));
    if (base.empty()) {
      for (const auto& [path, values] : conds) put(root, path, YAML::Node(values.front()));
    }
    if (!present(root, r.path)) {
      // One of exclusive alternatives ("give exactly one of a, b and c"), or inside one: the others go.
      const std::string one = "give exactly one of ";
      std::string prefix;
      for (const auto& part : split(r.path, '.')) {
        const std::string parent = prefix;
        prefix = prefix.empty() ? part : prefix + "." + part;
        const schema::Key* k = key_at(prefix);
        if (!k || k->absent.rfind(one, 0) != 0 || parent.empty()) continue;
        YAML::Node map = node_at(root, parent);
        const std::string names = std::regex_replace(k->absent.substr(one.size()), std::regex(" and "), ", ");
        for (const auto& other : split(names, ',')) {
          if (map.IsMap() && trimmed(other) != k->name) map.remove(trimmed(other));
        }
      }
      put(root, r.path, example(*r.key));
    }
    YAML::Emitter out;
    out << root;
    const std::string file = write_text(dir + "/variant.yaml", std::string(out.c_str()) + "\n");
    ++total;
    try {
      load_config(file);
      ++loaded;
    } catch (const ConfigError& e) {
      refused += " " + r.path + " (" + e.what() + ")";
      EXPECT_EQ(std::string(e.what()).find("unknown key"), std::string::npos)
          << r.path << " (in " << (base.empty() ? "ch3_ilc_pmlm.yaml, conditions set" : base) << "): " << e.what();
    }
  }
  std::filesystem::remove_all(dir);
  std::printf("schema: %d of %d single-key variants load as they are; the others:%s\n", loaded, total, refused.c_str());
  // Nearly all load as they are; the rest fail on their example value (a file that is not
  // there, a static gain), which the loader read and checked: never as unknown.
  EXPECT_GE(loaded * 100, total * 95) << loaded << " of " << total;
}
