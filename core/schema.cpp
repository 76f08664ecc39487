#include "core/schema.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/config.hpp"

namespace iterum::config::schema {

std::string shown(std::string v) {
  for (char& c : v) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';  // control characters
  }
  return v.size() > 60 ? v.substr(0, 57) + "..." : v;
}

namespace {

int saturated(long v) {
  return static_cast<int>(std::clamp<long>(v, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}

Key make(std::string name, std::string type, std::string unit, std::string description, Constraint c) {
  Key k;
  k.name = std::move(name);
  k.type = std::move(type);
  k.unit = std::move(unit);
  k.description = std::move(description);
  k.constraint = std::move(c);
  return k;
}

// A table cell: no line breaks, no column separators.
std::string cell(std::string s) {
  for (char& c : s) {
    if (c == '\n') c = ' ';
  }
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

void collect(const SectionSpec& spec, const std::string& prefix, std::vector<Row>& out) {
  for (const auto& k : spec.keys) {
    const std::string path = prefix.empty() ? k.name : prefix + "." + k.name;
    out.push_back({path, &k});
    if (k.section) collect(*k.section, k.is_list ? path + "[]" : path, out);
  }
}

}  // namespace

Constraint positive() { return {"> 0", [](double v) { return v > 0.0; }, "must be positive", true}; }
Constraint non_negative() { return {">= 0", [](double v) { return !(v < 0.0); }, "must be >= 0", true}; }
Constraint between(long low, long high) {
  const std::string lo = std::to_string(low), hi = std::to_string(high);
  return {lo + " to " + hi, [=](double v) { return !(v < static_cast<double>(low) || v > static_cast<double>(high)); },
          "must be between " + lo + " and " + hi, false};
}
Constraint at_least(long low) {
  return {">= " + std::to_string(low), [=](double v) { return !(v < static_cast<double>(low)); },
          "must be >= " + std::to_string(low), false};
}
Constraint rule(std::string text, std::function<bool(double)> ok, std::string message) {
  return {std::move(text), std::move(ok), std::move(message), false};
}
Constraint documented(std::string text) { return {std::move(text), {}, "", false}; }
Constraint also(Constraint c, const std::string& more) {
  c.text += (c.text.empty() ? "" : "; ") + more;
  return c;
}

const Key* SectionSpec::find(const std::string& name) const {
  for (const auto& k : keys) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

Key number(std::string name, std::optional<double> fallback, std::string unit, std::string description, Constraint c) {
  Key k = make(std::move(name), "number", std::move(unit), std::move(description), std::move(c));
  if (fallback) k.fallback = *fallback;
  return k;
}
Key whole(std::string name, std::optional<long> fallback, std::string unit, std::string description, Constraint c) {
  Key k = make(std::move(name), "whole number", std::move(unit), std::move(description), std::move(c));
  if (fallback) k.fallback = static_cast<double>(*fallback);
  return k;
}
Key flag(std::string name, bool fallback, std::string description) {
  Key k = make(std::move(name), "true/false", "", std::move(description), {});
  k.fallback = fallback;
  return k;
}
Key text(std::string name, std::optional<std::string> fallback, std::string description) {
  Key k = make(std::move(name), "text", "", std::move(description), {});
  if (fallback) k.fallback = *fallback;
  return k;
}
Key choice(std::string name, std::vector<std::string> allowed, std::optional<std::string> fallback,
           std::string description) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  Key k = make(std::move(name), "one of " + list, "", std::move(description), {});
  k.choices = std::move(allowed);
  if (fallback) k.fallback = *fallback;
  return k;
}
Key numbers(std::string name, std::string shape, std::string unit, std::string description, Constraint c) {
  return make(std::move(name), shape.empty() ? "list of numbers" : "list of numbers " + shape, std::move(unit),
              std::move(description), std::move(c));
}
Key texts(std::string name, std::string description) {
  return make(std::move(name), "list of texts", "", std::move(description), {});
}
Key section(std::string name, const SectionSpec& spec, std::string description) {
  Key k = make(std::move(name), "section", "", std::move(description), {});
  k.section = &spec;
  k.absent = "(optional)";
  return k;
}
Key entries(std::string name, const SectionSpec& spec, std::string description) {
  Key k = make(std::move(name), "list of sections", "", std::move(description), {});
  k.section = &spec;
  k.is_list = true;
  return k;
}

std::string shown_number(double v) {
  char buf[40];
  if (v == std::floor(v) && std::abs(v) < 1e15) {  // a whole number as one: 10, not 1e+01
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::vector<Row> rows(const SectionSpec& top) {
  std::vector<Row> out;
  collect(top, "", out);
  return out;
}

std::string reference(const SectionSpec& top) {
  std::ostringstream os;
  os << "| key | type | default | unit | description | constraint | read when |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& [path, k] : rows(top)) {
    std::string dflt = k->absent;
    if (const auto* d = std::get_if<double>(&k->fallback)) dflt = shown_number(*d);
    if (const auto* b = std::get_if<bool>(&k->fallback)) dflt = *b ? "true" : "false";
    if (const auto* t = std::get_if<std::string>(&k->fallback)) dflt = t->empty() ? "\"\"" : *t;
    if (dflt.empty()) dflt = "required";
    os << "| " << path << " | " << cell(k->type) << " | " << cell(dflt) << " | " << cell(k->unit) << " | "
       << cell(k->description) << " | " << cell(k->constraint.text) << " | " << cell(k->when) << " |\n";
  }
  return os.str();
}

// ---- Section ---------------------------------------------------------------------------

Section::Section(const std::string& file, YAML::Node node, std::string path, const SectionSpec& spec, int header_line)
    : file_(file), node_(std::move(node)), path_(std::move(path)), spec_(&spec), header_line_(header_line) {}

void Section::fail_at(const YAML::Node& n, const std::string& key, const std::string& what) const {
  std::ostringstream os;
  os << file_;
  const auto mark = n.Mark();
  if (mark.line >= 0) {
    os << ':' << mark.line + 1;
    os << ": " << shown(full(key)) << ": " << what;
  } else {  // a value given on the command line (core/config.cpp builds it without marks)
    YAML::Emitter value;
    value << YAML::Flow << n;
    os << " (--set " << full(key) << "=" << value.c_str() << "): " << what;
  }
  throw ConfigError(os.str());
}

void Section::fail(const std::string& key, const std::string& what) const {
  if (!has(key)) fail_missing(key, what);
  fail_at(node_[key], key, what);
}

void Section::fail_missing(const std::string& key, const std::string& what) const {
  std::ostringstream os;
  os << file_;
  const int line = header_line_ == -2 ? node_.Mark().line : header_line_;
  if (line >= 0) os << ':' << line + 1;
  os << ": " << shown(full(key)) << ": " << what;
  throw ConfigError(os.str());
}

const Key& Section::declared(const std::string& key) const {
  const Key* k = spec_->find(key);
  if (!k) throw std::logic_error("config schema: " + full(key) + " is read but not declared (core/config_*.cpp)");
  return *k;
}

bool Section::has(const std::string& key) const { return node_[key].IsDefined() && !node_[key].IsNull(); }

std::string Section::scalar_text(const std::string& key) const {
  return node_[key].IsScalar() ? shown(node_[key].Scalar()) : std::string("(not a value)");
}

double Section::checked(const std::string& key, double v, const Constraint& c) const {
  if (c.ok && !c.ok(v)) fail(key, c.shows_value ? c.message + ", got " + scalar_text(key) : c.message);
  return v;
}

double Section::number(const std::string& key) {
  const Key& k = declared(key);
  const auto* d = std::get_if<double>(&k.fallback);
  return checked(key, number_impl(key, d), k.constraint);
}

double Section::number_as(const std::string& key, std::optional<double> fallback, const Constraint& c) {
  declared(key);
  return checked(key, number_impl(key, fallback ? &*fallback : nullptr), c);
}

long Section::integer(const std::string& key) {
  const Key& k = declared(key);
  const long v = integer_impl(key, std::get_if<double>(&k.fallback));
  checked(key, static_cast<double>(v), k.constraint);
  return v;
}

int Section::whole(const std::string& key) {
  const Key& k = declared(key);
  const int v = saturated(integer_impl(key, std::get_if<double>(&k.fallback)));
  checked(key, v, k.constraint);
  return v;
}

bool Section::boolean(const std::string& key) {
  const Key& k = declared(key);
  used_.insert(key);
  if (!has(key)) return std::get<bool>(k.fallback);
  const YAML::Node n = node_[key];
  if (!n.IsScalar()) fail(key, "expected true or false");
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "expected true or false, got '" + shown(n.Scalar()) + "'");
  }
}

std::string Section::text(const std::string& key) {
  const Key& k = declared(key);
  return text_impl(key, std::get_if<std::string>(&k.fallback));
}

std::string Section::choice(const std::string& key) {
  const Key& k = declared(key);
  const std::string v = text_impl(key, std::get_if<std::string>(&k.fallback));
  for (const auto& a : k.choices) {
    if (a == v) return v;
  }
  std::string list;
  for (const auto& a : k.choices) list += (list.empty() ? "" : ", ") + a;
  fail(key, "'" + shown(v) + "' is not one of: " + list);
}

Section Section::child(const std::string& key) {
  const Key& k = declared(key);
  used_.insert(key);
  if (!has(key)) fail_missing(key, "required section is missing");
  if (!node_[key].IsMap()) fail(key, "expected a mapping (key: value lines)");
  int line = -1;
  for (const auto& kv : node_) {
    if (kv.first.as<std::string>() == key) line = kv.first.Mark().line;
  }
  return Section(file_, node_[key], full(key), *k.section, line);
}

Section Section::entry(const std::string& key, const YAML::Node& n, const std::string& label, int header_line) const {
  return Section(file_, n, full(key) + label, *declared(key).section, header_line);
}

void Section::done() const {
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    // A key from --set has no line: name it with its value, as given.
    if (!used_.count(k)) fail_at(kv.first.Mark().line >= 0 ? kv.first : kv.second, k, "unknown key");
  }
}

void Section::mark_used(const std::string& key) {
  declared(key);
  used_.insert(key);
}

YAML::Node Section::node_of(const std::string& key) {
  declared(key);
  used_.insert(key);
  if (!has(key)) fail_missing(key, "required value is missing");
  return node_[key];
}

std::vector<std::string> Section::text_list(const std::string& key) {
  declared(key);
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

std::vector<double> Section::numbers(const std::string& key, std::size_t count) {
  declared(key);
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

double Section::number_impl(const std::string& key, const double* fallback) {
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

long Section::integer_impl(const std::string& key, const double* fallback) {
  const double v = number_impl(key, fallback);
  if (std::floor(v) != v || std::abs(v) > 1e15) fail(key, "expected a whole number, got " + scalar_text(key));
  return static_cast<long>(v);
}

std::string Section::text_impl(const std::string& key, const std::string* fallback) {
  used_.insert(key);
  if (!has(key)) {
    if (fallback) return *fallback;
    fail_missing(key, "required value is missing");
  }
  if (!node_[key].IsScalar()) fail(key, "expected a single value");
  return node_[key].Scalar();
}

}  // namespace iterum::config::schema
