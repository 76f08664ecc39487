#include "core/log.hpp"

#include <unistd.h>

#include <spdlog/logger.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <array>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace iterum::log {
namespace {

constexpr std::array<const char*, 6> kNames{"trace", "debug", "info", "warn", "error", "off"};

spdlog::level::level_enum to_spdlog(Level l) {
  switch (l) {
    case Level::kTrace: return spdlog::level::trace;
    case Level::kDebug: return spdlog::level::debug;
    case Level::kInfo: return spdlog::level::info;
    case Level::kWarn: return spdlog::level::warn;
    case Level::kError: return spdlog::level::err;
    case Level::kOff: break;
  }
  return spdlog::level::off;
}

// Our level names in the line ("warn", not spdlog's "warning": the word --log-level takes).
class LevelFlag final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& m, const std::tm&, spdlog::memory_buf_t& dest) override {
    const char* n = m.level == spdlog::level::trace   ? kNames[0]
                    : m.level == spdlog::level::debug ? kNames[1]
                    : m.level == spdlog::level::info  ? kNames[2]
                    : m.level == spdlog::level::warn  ? kNames[3]
                                                      : kNames[4];
    dest.append(n, n + std::strlen(n));
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<LevelFlag>(); }
};

std::string host_name() {
  char b[256] = {};
  if (::gethostname(b, sizeof b - 1) != 0 || b[0] == '\0') return "unknown-host";
  return b;
}

// "%" in a role or host name would be a pattern flag.
std::string escaped(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '%' ? std::string("%%") : std::string(1, c);
  return out;
}

std::unique_ptr<spdlog::formatter> formatter_for(const std::string& role) {
  auto f = std::make_unique<spdlog::pattern_formatter>();
  f->add_flag<LevelFlag>('*').set_pattern("%Y-%m-%d %H:%M:%S.%f [" + escaped(role) + "@" + escaped(host_name()) +
                                          "] %*: %v");
  return f;
}

struct State {
  std::string role = "iterum";
  Level level = Level::kInfo;
  std::shared_ptr<spdlog::sinks::stderr_sink_mt> terminal = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  std::shared_ptr<spdlog::logger> logger = std::make_shared<spdlog::logger>("iterum", terminal);
  std::unique_ptr<spdlog::formatter> formatter;
  State() { configure(); }
  void configure() {
    formatter = formatter_for(role);
    logger->set_formatter(formatter->clone());  // every sink, the file's too
    logger->set_level(to_spdlog(level));
    logger->flush_on(spdlog::level::trace);  // a line is in the file when the process dies
  }
};

State& state() {
  static State s;
  return s;
}

}  // namespace

const char* level_name(Level level) { return kNames[static_cast<std::size_t>(level)]; }

std::optional<Level> parse_level(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (name == kNames[i]) return static_cast<Level>(i);
  }
  return std::nullopt;
}

std::string level_error(std::string_view name) {
  std::string levels;
  for (const char* n : kNames) levels += (levels.empty() ? "" : ", ") + std::string(n);
  return "unknown log level \"" + std::string(name) + "\" (one of " + levels + ")";
}

void init(const std::string& role, Level level) {
  State& s = state();
  s.role = role;
  s.level = level;
  s.configure();
}

void set_level(Level level) {
  state().level = level;
  state().logger->set_level(to_spdlog(level));
}

Level level() { return state().level; }

bool enabled(Level level) { return level != Level::kOff && state().logger->should_log(to_spdlog(level)); }

void also_to_file(const std::string& path) {
  State& s = state();
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> file;
  try {
    file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path);
  } catch (const spdlog::spdlog_ex& e) {
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  }
  file->set_formatter(s.formatter->clone());
  s.terminal->set_level(spdlog::level::warn);
  s.logger->sinks().push_back(std::move(file));
}

void write(Level level, std::string_view text) {
  if (!enabled(level)) return;
  auto& logger = *state().logger;
  const auto l = to_spdlog(level);
  for (;;) {
    const std::size_t nl = text.find('\n');
    logger.log(l, spdlog::string_view_t(text.data(), nl == std::string_view::npos ? text.size() : nl));
    if (nl == std::string_view::npos || nl + 1 == text.size()) return;  // a trailing newline ends the text
    text.remove_prefix(nl + 1);
  }
}

std::string format_line(Level level, std::string_view text) {
  spdlog::details::log_msg m(spdlog::source_loc{}, "iterum", to_spdlog(level),
                             spdlog::string_view_t(text.data(), text.size()));
  spdlog::memory_buf_t b;
  state().formatter->format(m, b);
  std::string line(b.data(), b.size());
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  return line;
}

}  // namespace iterum::log
