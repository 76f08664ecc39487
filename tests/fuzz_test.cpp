// Property-based fuzzing (rapidcheck) of what comes from outside: config files and DDS
// samples. In the suite each property runs a bounded number of cases (seconds); for a
// longer campaign: RC_PARAMS="max_success=100000" build/bin/fuzz_tests
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

#include "core/config.hpp"
#include "components/sample_checks.hpp"
#include "test_util.hpp"

using namespace iterum;

namespace {
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Values that have broken config loaders before: wrong types, extremes, YAML syntax.
const std::vector<std::string> kNasty = {"-1", "0", "1e999", "-1e999", ".nan", ".inf", "nan", "[", "]", "{", "{}",
                                         "[]", "''", "\"", "abc", "~", "null", "true", "1e-320", "99999999999999999999",
                                         "[1, 2, 3]", "{a: 1}", "&a", "*a", "!!binary x", "\t", ": :", "- x",
                                         std::string(300, 'x'), "0x10", "1_000", "2018-01-01",
                                         "2147483647", "4294967298", "-2147483649",  // int's edges
                                         std::string(3000, '[') + std::string(3000, ']')};  // beyond yaml-cpp's depth

// Every shipped config, and each a mutant of: a line deleted, duplicated, its value
// replaced by a nasty one, its indentation changed, or bytes inserted.
std::string mutate(const std::string& text, int kind, std::size_t line, std::size_t pick, char byte) {
  auto ls = lines_of(text);
  if (ls.empty()) return text;
  const std::size_t i = line % ls.size();
  switch (kind % 5) {
    case 0: ls.erase(ls.begin() + static_cast<std::ptrdiff_t>(i)); break;
    case 1: ls.insert(ls.begin() + static_cast<std::ptrdiff_t>(i), ls[i]); break;
    case 2: {
      const auto colon = ls[i].find(':');
      if (colon != std::string::npos) ls[i] = ls[i].substr(0, colon + 1) + " " + kNasty[pick % kNasty.size()];
      break;
    }
    case 3: ls[i] = (pick % 2 ? "  " : "") + ls[i].substr(std::min<std::size_t>(ls[i].size(), pick % 3)); break;
    case 4: ls[i].insert(std::min(ls[i].size(), pick % 40), 1, byte); break;
  }
  std::string out;
  for (const auto& l : ls) out += l + "\n";
  return out;
}
}  // namespace

RC_GTEST_PROP(Fuzz, ConfigLoaderRejectsWithFileLineAndKeyOrAccepts, ()) {
  static const std::vector<std::string> shipped = [] {
    std::vector<std::string> v;
    for (const auto& e : std::filesystem::directory_iterator(test::source_dir() + "/configs")) {
      v.push_back(test::read_text(e.path().string()));
    }
    return v;
  }();
  const auto which = *rc::gen::inRange<std::size_t>(0, shipped.size());
  const auto kind = *rc::gen::inRange(0, 5);
  const auto line = *rc::gen::inRange<std::size_t>(0, 200);
  const auto pick = *rc::gen::inRange<std::size_t>(0, 1000);
  const auto byte = *rc::gen::inRange<int>(1, 256);
  const std::string dir = test::scratch_dir("fuzz");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/mutant.yaml";
  std::ofstream(path) << mutate(shipped[which], kind, line, pick, static_cast<char>(byte));
  try {
    const auto c = config::load_config(path);
    RC_ASSERT(c.trials >= 1);
    RC_ASSERT(c.sample_time_s > 0.0);
    RC_ASSERT(c.samples_per_trial() >= 2);
  } catch (const config::ConfigError& e) {
    // "FILE:LINE: key.path: what" (or a YAML syntax error at a line); a mutated key may be
    // any text, so only its presence is checked.
    static const std::regex shape("^" + std::regex_replace(path, std::regex(R"([.^$|()\[\]{}*+?\\/])"), R"(\$&)") +
                                  R"(:[0-9]+: .+: .+)");
    const std::string what = e.what();
    if (!std::regex_match(what, shape) || what.find('\n') != std::string::npos || what.size() > 400) {
      RC_FAIL("badly shaped message: " + what);
    }
  }
  // Anything else escaping (std::exception, a crash) fails the property.
}

namespace {
rc::Gen<std::vector<double>> channel(std::size_t n) {
  // Mostly the right length and finite; sometimes not, to probe each check.
  return rc::gen::mapcat(rc::gen::weightedOneOf<std::size_t>({{6, rc::gen::just(n)},
                                                              {1, rc::gen::inRange<std::size_t>(0, n + 3)}}),
                         [](std::size_t len) {
                           return rc::gen::container<std::vector<double>>(
                               len, rc::gen::weightedOneOf<double>(
                                        {{30, rc::gen::map(rc::gen::inRange(-1000000, 1000000),
                                                           [](int v) { return v * 1e-3; })},
                                         {1, rc::gen::just(std::numeric_limits<double>::quiet_NaN())},
                                         {1, rc::gen::just(std::numeric_limits<double>::infinity())}}));
                         });
}
bool fits(const std::vector<double>& v, std::size_t n) {
  if (v.size() != n) return false;
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}
}  // namespace

RC_GTEST_PROP(Fuzz, TrialRecordIsUsedExactlyWhenEveryChannelFits, ()) {
  const std::size_t n = *rc::gen::inRange<std::size_t>(1, 12);
  const std::uint32_t count = *rc::gen::inRange<std::uint32_t>(0, 5);
  msg::TrialRecord m;
  m.trial(*rc::gen::arbitrary<std::uint32_t>());
  m.axes(*rc::gen::weightedOneOf<std::uint32_t>({{8, rc::gen::just(1u)}, {1, rc::gen::arbitrary<std::uint32_t>()}}));
  m.reference_m(*channel(n));
  m.reference_offset_m(*channel(n));
  m.rbf_offset_m(*channel(n));
  m.position_m(*channel(n));
  m.feedback_V(*channel(n));
  m.feedforward_V(*channel(n));
  m.control_V(*channel(n));
  m.applied_input(*channel(n));
  m.parameter_count(*rc::gen::weightedOneOf<std::uint32_t>({{8, rc::gen::just(count)},
                                                            {1, rc::gen::arbitrary<std::uint32_t>()}}));
  m.parameter_estimates(*channel(n * count));
  const bool expected = fits(m.reference_m(), n) && fits(m.reference_offset_m(), n) && fits(m.rbf_offset_m(), n) &&
                        fits(m.position_m(), n) && fits(m.feedback_V(), n) && fits(m.feedforward_V(), n) &&
                        fits(m.control_V(), n) && fits(m.applied_input(), n) && m.axes() == 1 &&
                        fits(m.parameter_estimates(), n * static_cast<std::size_t>(m.parameter_count()));
  roles::TrialData d;
  RC_ASSERT(checks::to_trial(m, n, 1, d) == expected);
  if (expected) {
    RC_ASSERT(d.position_m.size() == static_cast<Eigen::Index>(n));
    RC_ASSERT(d.estimates.cols() == static_cast<Eigen::Index>(m.parameter_count()));
  }
}

RC_GTEST_PROP(Fuzz, LearningUpdateIsUsedExactlyWhenItFitsTheRun, ()) {
  const std::size_t n = *rc::gen::inRange<std::size_t>(1, 12);
  const std::uint64_t run = *rc::gen::arbitrary<std::uint64_t>();
  msg::LearningUpdate u;
  u.run_id(*rc::gen::weightedOneOf<std::uint64_t>({{8, rc::gen::just(run)}, {1, rc::gen::arbitrary<std::uint64_t>()}}));
  u.apply_to_trial(*rc::gen::inRange<std::uint32_t>(0, 6));
  auto maybe_empty = [&] { return *rc::gen::weightedOneOf<std::vector<double>>({{1, rc::gen::just(std::vector<double>{})}, {2, channel(n)}}); };
  u.reference_offset_m(maybe_empty());
  u.feedforward_V(maybe_empty());
  u.reference_m(maybe_empty());
  u.pid_gains(*rc::gen::weightedOneOf<std::vector<double>>({{1, rc::gen::just(std::vector<double>{})}, {2, channel(3)}}));
  const std::uint32_t min_trial = *rc::gen::inRange<std::uint32_t>(1, 4);
  auto ok = [&](const std::vector<double>& v) { return v.empty() || fits(v, n); };
  bool gains = u.pid_gains().empty() || fits(u.pid_gains(), 3);
  for (double g : u.pid_gains()) gains = gains && g >= 0.0;
  const bool expected = u.run_id() == run && u.apply_to_trial() >= min_trial && ok(u.reference_offset_m()) &&
                        ok(u.feedforward_V()) && ok(u.reference_m()) && gains;
  RC_ASSERT(checks::valid_update(u, run, min_trial, n) == expected);
}
