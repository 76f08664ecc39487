#include "core/log.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <iomanip>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace iterum::log {
namespace {

std::string host() {
  char b[256] = {};
  ::gethostname(b, sizeof b - 1);
  return b;
}

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// What `f` logs on stderr, with the process' role and level restored afterwards.
template <class F>
std::vector<std::string> logged(const std::string& role, Level level, F f) {
  init(role, level);
  testing::internal::CaptureStderr();
  f();
  const std::string err = testing::internal::GetCapturedStderr();
  init("iterum", Level::kInfo);
  return lines_of(err);
}

// "YYYY-MM-DD HH:MM:SS.ffffff" as local time, in seconds since the epoch.
double seconds_of(const std::string& stamp) {
  std::tm tm{};
  std::istringstream in(stamp.substr(0, 19));
  in >> std::get_time(&tm, "%Y-%m-%d %H:%M:%S");
  tm.tm_isdst = -1;
  return static_cast<double>(std::mktime(&tm)) + std::stod("0" + stamp.substr(19));
}

TEST(Log, OneFormatWallClockMicrosecondsRoleHostLevel) {
  const double before = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const auto lines = logged("controller", Level::kInfo, [] { warn("no measurement within {:.1f} s", 2.0); });
  const double after = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  ASSERT_EQ(lines.size(), 1u);
  const std::regex line(R"(^(\d{4}-\d{2}-\d{2} \d{2}:\d{2}:\d{2}\.\d{6}) \[controller@([^\]]+)\] warn: (.*)$)");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(lines[0], m, line)) << lines[0];
  EXPECT_EQ(m[2].str(), host());
  EXPECT_EQ(m[3].str(), "no measurement within 2.0 s");
  // The wall clock of the moment it was logged (local time), to the microsecond.
  const double t = seconds_of(m[1].str());
  EXPECT_GE(t, before - 1e-6) << m[1].str();
  EXPECT_LE(t, after + 1e-6) << m[1].str();
}

TEST(Log, EachLevelHasItsName) {
  const auto lines = logged("plant", Level::kTrace, [] {
    trace("t");
    debug("d");
    info("i");
    warn("w");
    error("e");
  });
  ASSERT_EQ(lines.size(), 5u);
  const char* expected[] = {"] trace: t", "] debug: d", "] info: i", "] warn: w", "] error: e"};
  for (std::size_t i = 0; i < lines.size(); ++i) {
    EXPECT_NE(lines[i].find(std::string("[plant@") + host() + expected[i]), std::string::npos) << lines[i];
  }
}

TEST(Log, TheLevelSuppressesWhatIsBelowIt) {
  const auto at_warn = logged("supervisor", Level::kWarn, [] {
    debug("d");
    info("i");
    warn("w");
    error("e");
  });
  ASSERT_EQ(at_warn.size(), 2u);
  EXPECT_NE(at_warn[0].find("warn: w"), std::string::npos);
  EXPECT_NE(at_warn[1].find("error: e"), std::string::npos);
  const auto off = logged("supervisor", Level::kOff, [] { error("e"); });
  EXPECT_TRUE(off.empty());
  const auto at_info = logged("supervisor", Level::kInfo, [] {
    EXPECT_FALSE(enabled(Level::kDebug));
    EXPECT_TRUE(enabled(Level::kInfo));
    debug("d");
    info("i");
  });
  ASSERT_EQ(at_info.size(), 1u);
  EXPECT_NE(at_info[0].find("info: i"), std::string::npos);
}

TEST(Log, AMultiLineTextKeepsTheFormatOnEveryLine) {
  const auto lines = logged("launcher", Level::kInfo, [] { write(Level::kError, "the end of plant.log:\n  | last words\n"); });
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[0].find("] error: the end of plant.log:"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("] error:   | last words"), std::string::npos) << lines[1];
}

TEST(Log, FormatLineIsTheLineTheLogWrites) {
  init("launcher", Level::kInfo);
  const std::string line = format_line(Level::kInfo, "--- the launcher's verdict: complete ---");
  init("iterum", Level::kInfo);
  const std::regex expected(R"(^\d{4}-\d{2}-\d{2} \d{2}:\d{2}:\d{2}\.\d{6} \[launcher@[^\]]+\] info: --- the launcher's verdict: complete ---$)");
  EXPECT_TRUE(std::regex_match(line, expected)) << line;
}

TEST(Log, LevelNamesParseAndABadOneIsRefused) {
  for (Level l : {Level::kTrace, Level::kDebug, Level::kInfo, Level::kWarn, Level::kError, Level::kOff}) {
    const auto parsed = parse_level(level_name(l));
    ASSERT_TRUE(parsed) << level_name(l);
    EXPECT_EQ(*parsed, l);
  }
  EXPECT_EQ(parse_level("warn"), Level::kWarn);
  for (const char* bad : {"warning", "WARN", "verbose", "", "info ", "5"}) EXPECT_FALSE(parse_level(bad)) << bad;
  EXPECT_EQ(level_error("loud"), "unknown log level \"loud\" (one of trace, debug, info, warn, error, off)");
}

}  // namespace
}  // namespace iterum::log
