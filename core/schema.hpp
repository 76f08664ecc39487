// The config schema's machinery: every key of every section is declared once, with its
// type, default, unit, description and constraint (as ros2's generate_parameter_library
// declares parameters), beside the reader of that section (core/config_*.cpp). The same
// declarations read the YAML (file:line:key errors) and print the reference
// (iterum check --schema).
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

namespace iterum::config::schema {

// What a value must satisfy: shown in the reference and, where `ok` is set, checked as the
// value is read. Without `ok` it is documentation only: the section's reader checks it
// beside, against other keys (e.g. tuning.ilc_trials against experiment.trials).
struct Constraint {
  std::string text;                // the reference's column, e.g. "> 0"
  std::function<bool(double)> ok;  // numbers and whole numbers
  std::string message;             // the error, e.g. "must be between 1 and 100000"
  bool shows_value = false;        // append ", got VALUE"
};
Constraint positive();      // "must be positive, got VALUE"
Constraint non_negative();  // "must be >= 0, got VALUE"
Constraint between(long low, long high);  // "must be between LOW and HIGH"
Constraint at_least(long low);            // "must be >= LOW"
Constraint rule(std::string text, std::function<bool(double)> ok, std::string message);
Constraint documented(std::string text);  // checked by the reader, against other keys
// c, and what the reader checks beside against other keys, e.g. "below the trial's period".
Constraint also(Constraint c, const std::string& more);

struct SectionSpec;

// One key of a section.
struct Key {
  std::string name;
  std::string type;  // as the reference shows it: number, whole number, true/false, ...
  std::variant<std::monostate, double, bool, std::string> fallback;  // monostate: no default
  std::string absent;  // shown as the default when there is none: what leaving the key out means
  std::string unit;
  std::string description;
  Constraint constraint;
  std::vector<std::string> choices;
  // "PATH: V1, V2": the key is read (so accepted) only when PATH has one of these values.
  std::string when;
  const SectionSpec* section = nullptr;  // a mapping, or (entries) each entry of a list
  bool is_list = false;                  // entries: its keys' paths are PATH[].KEY

  Key&& only_when(std::string condition) && { when = std::move(condition); return std::move(*this); }
  Key&& if_absent(std::string meaning) && { absent = std::move(meaning); return std::move(*this); }
  Key&& typed(std::string t) && { type = std::move(t); return std::move(*this); }
  bool required() const { return std::holds_alternative<std::monostate>(fallback) && absent.empty(); }
};

// A mapping of the config: its keys in the order the reference lists them.
struct SectionSpec {
  std::string description;
  std::vector<Key> keys;
  const Key* find(const std::string& name) const;
};

// Declarations. A number or whole number without a default (nullopt) is required, unless
// .if_absent(...) says what its absence means (the reader then asks has() first).
Key number(std::string name, std::optional<double> fallback, std::string unit, std::string description,
           Constraint c = {});
Key whole(std::string name, std::optional<long> fallback, std::string unit, std::string description,
          Constraint c = {});
Key flag(std::string name, bool fallback, std::string description);
Key text(std::string name, std::optional<std::string> fallback, std::string description);
Key choice(std::string name, std::vector<std::string> allowed, std::optional<std::string> fallback,
           std::string description);
Key numbers(std::string name, std::string shape, std::string unit, std::string description, Constraint c = {});
Key texts(std::string name, std::string description);
Key section(std::string name, const SectionSpec& spec, std::string description);  // optional unless if_absent("")
Key entries(std::string name, const SectionSpec& spec, std::string description);  // a list of mappings

// Every key with its dotted path (list entries as "thesis.figures[].label"), depth first.
struct Row {
  std::string path;
  const Key* key;
};
std::vector<Row> rows(const SectionSpec& top);
// The reference: one Markdown table of every key.
std::string reference(const SectionSpec& top);
// A value as the reference shows it (shortest text that reads back to the same double).
std::string shown_number(double v);
// A value as an error message shows it: one line, at most 60 characters.
std::string shown(std::string v);

// Walks one mapping of the YAML tree by its SectionSpec, remembers which keys were read, and
// turns every problem into "FILE:LINE: KEY: what is wrong". Reading a key the spec does not
// declare is a programming error (std::logic_error): the schema is the list of keys.
class Section {
 public:
  // header_line: 0-based line of the key that opens this section, where a missing key is
  // reported (yaml-cpp marks a mapping at its first entry instead).
  Section(const std::string& file, YAML::Node node, std::string path, const SectionSpec& spec, int header_line = -2);

  [[noreturn]] void fail_at(const YAML::Node& n, const std::string& key, const std::string& what) const;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  [[noreturn]] void fail_missing(const std::string& key, const std::string& what) const;

  bool has(const std::string& key) const;
  bool has_child(const std::string& key) const { return has(key); }

  // The declared default (or required) and constraint.
  double number(const std::string& key);
  // A key whose default or constraint depends on another key (its declaration says so).
  double number_as(const std::string& key, std::optional<double> fallback, const Constraint& c);
  long integer(const std::string& key);
  // A whole number for an int setting: one beyond int's range saturates, so the range check
  // rejects it rather than seeing it wrapped (trials: 4294967298 is not 2).
  int whole(const std::string& key);
  bool boolean(const std::string& key);
  std::string text(const std::string& key);
  std::string choice(const std::string& key);

  Section child(const std::string& key);
  // The i-th entry (0-based) of a list of mappings, as PATH[label].
  Section entry(const std::string& key, const YAML::Node& n, const std::string& label, int header_line = -2) const;

  // Call after reading: any key not read is unknown (a typo must not pass silently).
  void done() const;

  void mark_used(const std::string& key);
  YAML::Node node_of(const std::string& key);
  std::vector<std::string> text_list(const std::string& key);            // non-empty, e.g. [10.0.0.1]
  std::vector<double> numbers(const std::string& key, std::size_t count);  // exactly count numbers

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  const Key& declared(const std::string& key) const;
  std::string full(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  std::string scalar_text(const std::string& key) const;
  double checked(const std::string& key, double v, const Constraint& c) const;
  double number_impl(const std::string& key, const double* fallback);
  long integer_impl(const std::string& key, const double* fallback);
  std::string text_impl(const std::string& key, const std::string* fallback);

  const std::string& file_;
  YAML::Node node_;
  std::string path_;
  const SectionSpec* spec_;
  int header_line_;
  std::set<std::string> used_;
};

}  // namespace iterum::config::schema
