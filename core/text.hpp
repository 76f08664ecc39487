// Small string helpers shared by the report, the reproduction table and the run reader:
// one copy of each instead of one per file.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace iterum::text {

// Without leading and trailing spaces (only ' ': the config's "A / B" terms).
inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(' ');
  const auto e = s.find_last_not_of(' ');
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

// Fit for a Markdown table cell: '|' escaped, line breaks as spaces.
inline std::string md(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

// Fit for HTML text and attribute values: & < > " escaped.
inline std::string html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// The fields of `s` between `sep`s (an empty `s` is one empty field); '\r' dropped, so a
// CRLF file reads as its LF twin.
inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

inline bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// One number through a printf format, e.g. format("%.4g", 0.5) == "0.5".
inline std::string format(const char* printf_format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, printf_format, v);
  return buf;
}

// A results unit as shown to a reader: "um" -> "µm"; "1" (an LTI plant's own unit) -> "".
inline std::string pretty_unit(const std::string& unit) {
  if (unit == "um") return "\xC2\xB5m";
  if (unit == "1") return "";
  return unit;
}

}  // namespace iterum::text
