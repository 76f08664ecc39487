// The one log of every Iterum process (spdlog): a line for people on stderr, never a
// protocol between processes (what one process learns of another travels as IDL samples).
// Every line has one format, whichever node wrote it:
//
//   2026-12-20 16:53:02.123456 [controller@hostname] warn: message
//
// wall clock (local time, microseconds), the process' role and host, the level. Each
// process names its role once at start (init); plant/ and learning/ never log (they
// return values), supervisor/ logs what a person running it should read.
#pragma once

#include <fmt/format.h>

#include <optional>
#include <string>
#include <string_view>

namespace iterum::log {

enum class Level { kTrace, kDebug, kInfo, kWarn, kError, kOff };

// "trace", "debug", "info", "warn", "error", "off" (as --log-level takes them).
const char* level_name(Level level);
std::optional<Level> parse_level(std::string_view name);
// The refusal of a bad --log-level, naming the value and the levels there are.
std::string level_error(std::string_view name);

// Once at start: the role ("plant", "controller", "supervisor", "launcher", "monitor",
// "iterum") and the level. Before it, a process logs as "iterum" at info.
void init(const std::string& role, Level level = Level::kInfo);
void set_level(Level level);
Level level();
bool enabled(Level level);

// Every line also to `path` (appended), and the terminal then shows only warnings and
// errors: an in-process run's log file beside its progress line. Throws std::runtime_error
// when the file cannot be opened.
void also_to_file(const std::string& path);

// Logs `text`, one line per line of it (a multi-line text keeps the format on each line).
void write(Level level, std::string_view text);
// The line write() would print now, for a file another process writes (the launcher's
// verdict in a node's log).
std::string format_line(Level level, std::string_view text);

template <class... A>
void trace(fmt::format_string<A...> f, A&&... a) {
  if (enabled(Level::kTrace)) write(Level::kTrace, fmt::format(f, std::forward<A>(a)...));
}
template <class... A>
void debug(fmt::format_string<A...> f, A&&... a) {
  if (enabled(Level::kDebug)) write(Level::kDebug, fmt::format(f, std::forward<A>(a)...));
}
template <class... A>
void info(fmt::format_string<A...> f, A&&... a) {
  if (enabled(Level::kInfo)) write(Level::kInfo, fmt::format(f, std::forward<A>(a)...));
}
template <class... A>
void warn(fmt::format_string<A...> f, A&&... a) {
  if (enabled(Level::kWarn)) write(Level::kWarn, fmt::format(f, std::forward<A>(a)...));
}
template <class... A>
void error(fmt::format_string<A...> f, A&&... a) {
  if (enabled(Level::kError)) write(Level::kError, fmt::format(f, std::forward<A>(a)...));
}

}  // namespace iterum::log
