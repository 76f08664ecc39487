#pragma once

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "core/config.hpp"
#include "core/roles.hpp"

namespace iterum::test {

inline std::string source_dir() { return ITERUM_SOURCE_DIR; }

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A scratch directory unique to this process.
inline std::string scratch_dir(const std::string& name) {
  return "/tmp/iterum-test-" + std::to_string(::getpid()) + "-" + name;
}

// A fresh scratch directory (scratch_dir), removed with everything in it at the end.
struct ScratchDir {
  std::string dir;
  explicit ScratchDir(const std::string& name) : dir(scratch_dir(name)) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

inline std::string write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

// The shipped config with one textual substitution applied.
inline std::string shipped_config_with(const std::string& from, const std::string& to) {
  std::string text = read_text(source_dir() + "/configs/ch3_ilc_pmlm.yaml");
  text = std::regex_replace(text, std::regex(from), to, std::regex_constants::format_first_only);
  return text;
}

// `text` with its first `from` replaced by `to` (a test fails when `from` is not there).
inline std::string replaced_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "not in the text: " << from;
    return text;
  }
  return text.replace(at, from.size(), to);
}

// The message load_config gives for `yaml` written to SCRATCH/bad.yaml ("" when it loads).
inline std::string config_error_of(const std::string& scratch, const std::string& yaml,
                                   const config::Overrides& overrides = {}) {
  std::filesystem::create_directories(scratch);
  const std::string path = write_text(scratch + "/bad.yaml", yaml);
  try {
    config::load_config(path, overrides);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

// One trial of the plant and controller roles of a config of two axes, as the nodes run it
// (no update); the controller's record.
inline const roles::TrialData& run_one_trial(roles::PlantRole& plant, roles::ControllerRole& ctl) {
  const int n = ctl.samples_per_trial();
  plant.begin_trial(1);
  ctl.begin_trial(1, {});
  double y[2], u[2], applied[2] = {0, 0};
  for (int k = 0; k < n; ++k) {
    plant.measure(y);
    ctl.step(k, y, applied, u);
    if (k + 1 < n) plant.apply(u, applied);
  }
  return ctl.record();
}

}  // namespace iterum::test
