// resolve_files: the one step that reads the file system for a config, after every section
// has been parsed: the identification results an adaptive feedforward takes its ripple
// frequency from, and the PKI directory of DDS Security. Paths are relative to the config's
// folder; problems name the key's file and line as the parser's do.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/config_sections.hpp"

namespace iterum::config::sections {

namespace fs = std::filesystem;

namespace {

fs::path beside_config(const std::string& config_path, const std::string& p) {
  fs::path out(p);
  return out.is_relative() ? fs::path(config_path).parent_path() / out : out;
}

// The dominant frequency an identification run found (identification.json).
void resolve_ripple_frequency(ExperimentConfig& c, Section& top) {
  auto& ctl = c.controller;
  if (ctl.feedforward != FeedforwardType::kAdaptiveRipple || ctl.ripple_frequency_from.empty()) return;
  Section f = top.child("controller").child("feedforward");
  const fs::path from = beside_config(c.source_file, ctl.ripple_frequency_from);
  std::ifstream js(from);
  if (!js) f.fail("ripple_frequency_from", "cannot open " + from.string());
  double per_mm = 0.0;
  try {
    per_mm = nlohmann::json::parse(js).at("dominant_frequency_per_mm").get<double>();
  } catch (const std::exception&) {
    f.fail("ripple_frequency_from", from.string() + " has no dominant_frequency_per_mm (not an identification.json?)");
  }
  if (!(per_mm > 0)) f.fail("ripple_frequency_from", "identified frequency is not positive");
  ctl.adaptive.ripple_spatial_frequency_per_m = learning::spatial_frequency_per_m_from_per_mm(per_mm);
}

void resolve_pki_dir(ExperimentConfig& c, Section& top) {
  auto& sec = c.dds.security;
  if (!sec.enabled) return;
  const fs::path dir = beside_config(c.source_file, sec.pki_dir);
  if (!fs::is_directory(dir)) {
    top.child("dds").child("security").fail(
        "pki_dir", "'" + sec.pki_dir + "' is not a directory (scripts/make-demo-pki DIR creates one)");
  }
  sec.pki_dir = fs::absolute(dir).lexically_normal().string();
}

}  // namespace

void resolve_files(ExperimentConfig& c, const YAML::Node& root) {
  Section top(c.source_file, root, "", config_spec(), 0);
  resolve_ripple_frequency(c, top);
  resolve_pki_dir(c, top);
}

}  // namespace iterum::config::sections
