#include "supervisor/report.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "supervisor/results.hpp"

namespace iterum::supervisor {
namespace {
namespace fs = std::filesystem;

constexpr const char* kMissingGnuplot = "iterum: gnuplot not found: no plots (apt-get install gnuplot-nox)";
constexpr int kGnuplotTimeoutS = 60;  // per figure; a hung gnuplot is killed, the report goes on

// ---------------------------------------------------------------- small helpers

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool is_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string trial_file(const char* stem, int trial) {
  char name[48];
  std::snprintf(name, sizeof name, "%s_%03d.csv", stem, trial);
  return name;
}

std::vector<std::string> split(const std::string& s, char sep) {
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

bool starts_with(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t i = 0; (i = s.find(from, i)) != std::string::npos; i += to.size()) s.replace(i, from.size(), to);
  return s;
}

// A gnuplot single-quoted string: no escapes inside, '' is a quote; no control characters.
std::string gp(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "''";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string md(const std::string& s) {  // inside a Markdown table cell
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

std::string html(const std::string& s) {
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

std::string base64(const std::string& bytes) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 | static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += t[v >> 18 & 63];
    out += t[v >> 12 & 63];
    out += t[v >> 6 & 63];
    out += t[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 | (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0);
    out += t[v >> 18 & 63];
    out += t[v >> 12 & 63];
    out += two ? t[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

// "um" -> "µm"; "1" (an LTI plant's own unit) -> no unit.
std::string pretty_unit(const std::string& u) {
  if (u == "um") return "\xC2\xB5m";
  if (u == "1") return "";
  return u;
}

std::string with_unit(const std::string& text, const std::string& unit) {
  return unit.empty() ? text : text + " (" + unit + ")";
}

// " µm" after a number; nothing for unit "1".
std::string unit_suffix(const std::string& unit) { return unit.empty() ? "" : " " + unit; }

// estimates_NNN.csv column "b_m_per_V_s2" -> {"b", "m/(V s²)"}.
std::pair<std::string, std::string> estimate_name_unit(const std::string& col) {
  const auto us = col.find('_');
  if (us == std::string::npos) return {col, ""};
  const std::string name = col.substr(0, us);
  std::string rest = col.substr(us + 1);
  std::string num, den;
  if (starts_with(rest, "per_")) {
    den = rest.substr(4);
  } else if (const auto p = rest.find("_per_"); p != std::string::npos) {
    num = rest.substr(0, p);
    den = rest.substr(p + 5);
  } else {
    num = rest;
  }
  auto words = [](const std::string& s) {
    std::string out;
    for (const auto& w : split(s, '_')) {
      if (w.empty()) continue;
      std::string x = w;
      if (x.size() > 1 && x.back() == '2' && std::isalpha(static_cast<unsigned char>(x[x.size() - 2]))) {
        x = x.substr(0, x.size() - 1) + "\xC2\xB2";
      }
      out += (out.empty() ? "" : " ") + x;
    }
    return out;
  };
  std::string unit = num.empty() ? "1" : words(num);
  if (!den.empty()) {
    const std::string d = words(den);
    unit += "/" + (d.find(' ') != std::string::npos ? "(" + d + ")" : d);
  }
  return {name, num.empty() && den.empty() ? "" : unit};
}

// ---------------------------------------------------------------- the run's data

struct TrialRow {
  int trial = 0;
  double e_max = 0, e_rms = 0;
  int lag = 0, held = 0;
  double wall_s = -1;  // from timing.csv; < 0 unknown
};

std::vector<TrialRow> read_trials(const std::string& dir) {
  std::vector<TrialRow> rows;
  std::istringstream in(read_text(dir + "/trials.csv"));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const auto f = split(line, ',');
    if (f.size() < 5) continue;
    TrialRow r;
    char* end = nullptr;
    r.trial = static_cast<int>(std::strtol(f[0].c_str(), &end, 10));
    if (end == f[0].c_str()) continue;
    r.e_max = std::strtod(f[1].c_str(), nullptr);
    r.e_rms = std::strtod(f[2].c_str(), nullptr);
    r.lag = static_cast<int>(std::strtol(f[3].c_str(), nullptr, 10));
    r.held = static_cast<int>(std::strtol(f[4].c_str(), nullptr, 10));
    rows.push_back(r);
  }
  std::istringstream tin(read_text(dir + "/timing.csv"));
  std::getline(tin, line);
  while (std::getline(tin, line)) {
    const auto f = split(line, ',');
    if (f.size() < 2) continue;
    const int t = static_cast<int>(std::strtol(f[0].c_str(), nullptr, 10));
    for (auto& r : rows) {
      if (r.trial == t) r.wall_s = std::strtod(f[1].c_str(), nullptr);
    }
  }
  return rows;
}

// A per-sample file's header, and for each column whether any sample is non-zero.
struct CsvShape {
  std::vector<std::string> columns;
  std::vector<bool> nonzero;
  long rows = 0;
  double first = 0, last = 0;  // of the first column (time)
  int index(const std::string& prefix) const {  // 1-based gnuplot column, 0 if absent
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (starts_with(columns[i], prefix)) return static_cast<int>(i) + 1;
    }
    return 0;
  }
};

CsvShape scan_csv(const std::string& path) {
  CsvShape s;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return s;
  s.columns = split(line, ',');
  s.nonzero.assign(s.columns.size(), false);
  while (std::getline(in, line)) {
    ++s.rows;
    const char* p = line.c_str();
    for (std::size_t c = 0; c < s.columns.size() && *p; ++c) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p) break;
      if (v != 0.0) s.nonzero[c] = true;
      if (c == 0) (s.rows == 1 ? s.first : s.last) = v;
      p = end;
      if (*p == ',') ++p;
    }
  }
  return s;
}

struct Machine {
  std::string host = "unknown", cpu = "unknown", system;
  long cpus = 0;
};

Machine machine() {
  Machine m;
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) == 0 && host[0]) m.host = host;
  cpu_set_t set;
  CPU_ZERO(&set);
  m.cpus = ::sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : ::sysconf(_SC_NPROCESSORS_ONLN);
  std::istringstream in(read_text("/proc/cpuinfo"));
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(key.find_last_not_of(" \t") + 1);
    if (key == "model name" || key == "Hardware" || key == "cpu model" || key == "Model") {
      const auto v = line.find_first_not_of(" \t", colon + 1);
      if (v != std::string::npos) {
        m.cpu = line.substr(v);
        if (key == "model name") break;
      }
    }
  }
  struct utsname u;
  if (::uname(&u) == 0) m.system = std::string(u.sysname) + " " + u.release + " " + u.machine;
  return m;
}

// ---------------------------------------------------------------- gnuplot

// The executable to run, or "" when there is none (never via a shell).
std::string find_executable(const std::string& name) {
  if (name.empty()) return {};
  // Absolute: the child changes into the results directory before exec.
  auto usable = [](const std::string& p) {
    struct stat st;
    std::error_code ec;
    return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0
               ? fs::absolute(p, ec).string()
               : std::string();
  };
  if (name.find('/') != std::string::npos) return usable(name);
  const char* path = std::getenv("PATH");
  for (const auto& d : split(path ? path : "", ':')) {
    if (std::string p = usable((d.empty() ? std::string(".") : d) + "/" + name); !p.empty()) return p;
  }
  return {};
}

// Runs `exe -e EXPR script` in `dir`; returns "" on success, else why it failed.
std::string run_gnuplot(const std::string& exe, const std::string& dir, const std::string& expr,
                        const std::string& script) {
  int err[2];
  if (::pipe2(err, O_CLOEXEC) != 0) return std::string("pipe: ") + std::strerror(errno);
  // Everything the child needs, prepared before fork (the caller may have threads).
  std::vector<std::string> args{exe, "-e", expr, script};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(err[0]);
    ::close(err[1]);
    return std::string("fork: ") + std::strerror(errno);
  }
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_RDWR);
    if (devnull < 0 || ::chdir(dir.c_str()) != 0) ::_exit(126);
    ::dup2(devnull, 0);
    ::dup2(devnull, 1);
    ::dup2(err[1], 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(err[1]);
  std::string diag;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kGnuplotTimeoutS);
  bool timed_out = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd p{err[0], POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left.count()));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(err[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    if (diag.size() < 65536) diag.append(buf, static_cast<std::size_t>(n));
  }
  ::close(err[0]);
  int status = 0;
  pid_t w;
  while ((w = ::waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
  }
  if (timed_out) return "timed out after " + std::to_string(kGnuplotTimeoutS) + " s";
  if (w != pid) return {};  // reaped elsewhere: the caller checks the output files
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {};
  // gnuplot's last message line says what went wrong.
  std::string last;
  for (const auto& l : split(diag, '\n')) {
    if (l.find_first_not_of(" \t^") != std::string::npos) last = l;
  }
  std::string why = WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                      : std::string("killed by signal ") + std::to_string(WTERMSIG(status));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) why = "cannot execute " + exe;
  return last.empty() ? why : why + ": " + last;
}

struct Figure {
  std::string name;      // file stem, and the script's `fig` value
  std::string caption;   // for the report
  std::string body;      // gnuplot commands drawing it (terminal and output already set)
  int width = 900, height = 500;
  std::string note;      // shown under the plot in the report
};

// Style every figure starts from.
const char* kStyle =
    "  reset\n"
    "  set encoding utf8\n"
    "  set datafile separator ','\n"
    "  set grid xtics ytics lc rgb '#d8d8d8' lw 1 dt 1\n"
    "  set border lc rgb '#404040'\n"
    "  set key opaque box lc rgb '#c0c0c0' samplen 2.5\n"
    "  set style line 1 lc rgb '#1f5fa8' lw 1.6 pt 7 ps 0.9\n"
    "  set style line 2 lc rgb '#c0392b' lw 1.6 pt 5 ps 0.9\n"
    "  set style line 3 lc rgb '#2e8b57' lw 1.6 pt 9 ps 0.9\n"
    "  set style line 4 lc rgb '#8e44ad' lw 1.6 pt 11 ps 0.9\n";

std::string figure_block(const Figure& f) {
  const std::string size = std::to_string(f.width) + "," + std::to_string(f.height);
  std::string s = "if (fig eq 'all' || fig eq '" + f.name + "') {\n";
  s += kStyle;
  s += "  if (use_cairo) {\n    set terminal pngcairo size " + size +
       " noenhanced font 'Sans,10' linewidth 1\n  } else {\n    set terminal png size " + size +
       " noenhanced\n  }\n";
  s += "  set output prefix.'" + f.name + ".png'\n" + f.body + "  set output\n";
  s += kStyle;
  s += "  set terminal svg size " + size + " dynamic noenhanced font 'Sans,11' background rgb 'white'\n";
  s += "  set output prefix.'" + f.name + ".svg'\n" + f.body + "  set output\n";
  return s + "}\n";
}

// x axis over [first, last] with about `count` labelled tics at 1, 2 or 5 times a power of ten
// (gnuplot's own choice crowds a half-width panel).
std::string time_axis(const CsvShape& s, int count) {
  const double span = s.last - s.first;
  if (!(span > 0) || !std::isfinite(span)) return {};
  const double raw = span / count, p = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw <= p ? p : raw <= 2 * p ? 2 * p : raw <= 5 * p ? 5 * p : 10 * p;
  return "  set xrange [" + fmt("%.10g", s.first) + ":" + fmt("%.10g", s.last) + "]\n  set xtics " +
         fmt("%.10g", step) + "\n  set mxtics 2\n";
}

// The panels' grid for n plots: one column up to two, then two columns.
void layout(int n, int& rows, int& cols) {
  cols = n <= 2 ? 1 : 2;
  rows = (n + cols - 1) / cols;
}

}  // namespace

// ---------------------------------------------------------------- the report

std::string machine_description() {
  const Machine m = machine();
  return m.host + ", " + std::to_string(m.cpus) + " CPUs (nproc), " + m.cpu + (m.system.empty() ? "" : ", " + m.system);
}

ReportStatus write_report(const std::string& dir, const ReportInputs& in) {
  ReportStatus st;
  auto warn = [&](const std::string& w) {
    st.warnings.push_back(w);
    if (in.warnings) std::fprintf(in.warnings, "%s\n", w.c_str());
  };
  try {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      warn("iterum: report: no results directory " + dir);
      return st;
    }
    // What the run was: summary.json, unless the caller says otherwise.
    nlohmann::json sum = nlohmann::json::object();
    if (const std::string text = read_text(dir + "/summary.json"); !text.empty()) {
      try {
        sum = nlohmann::json::parse(text);
      } catch (const std::exception& e) {
        warn("iterum: report: unreadable summary.json: " + std::string(e.what()));
      }
    }
    auto field = [&](const std::string& given, const char* key) -> std::string {
      if (!given.empty()) return given;
      const auto it = sum.find(key);
      if (it != sum.end() && it->is_string()) return it->get<std::string>();
      if (it != sum.end() && it->is_number()) return it->dump();
      return {};
    };
    auto number = [&](const char* key, double fallback) {
      const auto it = sum.find(key);
      return it != sum.end() && it->is_number() ? it->get<double>() : fallback;
    };
    const std::string experiment = field(in.experiment, "experiment");
    const std::string config_file = field(in.config_file, "config_file");
    const std::string mode = field(in.mode, "mode");
    const std::string timing = field(in.timing, "timing");
    const std::string status = field("", "status");
    const std::vector<TrialRow> trials = read_trials(dir);
    const int planned = static_cast<int>(number("trials_planned", -1));
    const double wall = number("wall_time_s", -1);
    const double h = number("sample_time_s", 0);

    // The per-sample files of the trials shown: first, middle, last.
    std::vector<const TrialRow*> shown;
    for (const auto* r : {trials.empty() ? nullptr : &trials.front(),
                          trials.empty() ? nullptr : &trials[(trials.size() - 1) / 2],
                          trials.empty() ? nullptr : &trials.back()}) {
      if (r && is_file(dir + "/" + trial_file("trial", r->trial)) &&
          std::find(shown.begin(), shown.end(), r) == shown.end()) {
        shown.push_back(r);
      }
    }
    const TrialRow* last = trials.empty() ? nullptr : &trials.back();
    const CsvShape last_shape =
        last ? scan_csv(dir + "/" + trial_file("trial", last->trial)) : CsvShape{};
    std::string unit = field(in.unit, "unit");
    if (unit.empty()) {  // from the header: error_<unit>
      const int e = last_shape.index("error_");
      if (e > 0) unit = last_shape.columns[static_cast<std::size_t>(e - 1)].substr(6);
    }
    const std::string u = pretty_unit(unit);
    const std::string axis_u = unit == "1" ? "plant output units" : u;  // what an error axis is labelled in
    const long samples = static_cast<long>(number("samples_per_trial", static_cast<double>(last_shape.rows)));
    const std::string title_head = experiment.empty() ? "" : experiment + ": ";

    // ------------------------------------------------ the figures
    std::vector<Figure> figs;
    if (!trials.empty()) {
      // Log scale when the errors span a decade or more (and all are positive and finite).
      bool positive = true;
      double lo = HUGE_VAL, hi = 0;
      for (const auto& r : trials) {
        positive = positive && r.e_max > 0 && r.e_rms > 0 && std::isfinite(r.e_max) && std::isfinite(r.e_rms);
        lo = std::min({lo, r.e_max, r.e_rms});
        hi = std::max({hi, r.e_max, r.e_rms});
      }
      const bool log_y = positive && hi >= 10 * lo;
      const int n = static_cast<int>(trials.size());
      Figure f{"convergence", "Convergence: e_max and e_rms per trial", "", 900, 500, ""};
      std::string& b = f.body;
      b += "  set title " + gp(title_head + "tracking error per trial") + "\n";
      b += "  set xlabel 'trial'\n  set ylabel " + gp(with_unit("tracking error", axis_u)) + "\n";
      b += "  set xrange [" + std::to_string(trials.front().trial - 0.5) + ":" +
           std::to_string(trials.back().trial + 0.5) + "]\n";
      if (n <= 30) b += "  set xtics 1\n";
      b += "  set format x '%.0f'\n";
      b += log_y ? "  set logscale y\n  set mytics 10\n  set grid mytics\n  set format y '%g'\n"
                 : "  set yrange [0:*]\n";
      b += "  set key top right\n";
      const std::string with = n <= 100 ? "linespoints" : "lines";
      b += "  plot 'trials.csv' skip 1 using 1:2 with " + with + " ls 1 title 'e_max (maximum |e|)', \\\n" +
           "       '' skip 1 using 1:3 with " + with + " ls 2 title 'e_rms (RMS of e)'\n";
      if (!log_y) {
        f.note = positive ? "Linear error scale: the errors span less than a decade."
                          : "Linear error scale: an error is zero or not finite.";
      }
      figs.push_back(f);
    }
    if (!shown.empty()) {
      const CsvShape sh = scan_csv(dir + "/" + trial_file("trial", shown.front()->trial));
      const int t = sh.index("time_s"), e = sh.index("error_");
      if (t > 0 && e > 0) {
        const int n = static_cast<int>(shown.size());
        Figure f{"tracking_error", "Tracking error of trials", "", 900, n == 1 ? 450 : 120 + 230 * n, ""};
        for (std::size_t i = 0; i < shown.size(); ++i) {
          f.caption += (i ? (i + 1 == shown.size() ? " and " : ", ") : " ") + std::to_string(shown[i]->trial);
        }
        std::string& b = f.body;
        b += "  set multiplot layout " + std::to_string(n) + ",1 title " +
             gp(title_head + "tracking error e = r - y") + "\n";
        b += "  set lmargin 12\n  set rmargin 3\n  unset key\n" + time_axis(sh, 10);
        for (int i = 0; i < n; ++i) {
          const TrialRow& r = *shown[static_cast<std::size_t>(i)];
          b += "  set title " + gp("trial " + std::to_string(r.trial) + ":  e_max = " + fmt("%.4g", r.e_max) +
                                   unit_suffix(u) + ",  e_rms = " + fmt("%.4g", r.e_rms) + unit_suffix(u)) + "\n";
          b += "  set ylabel " + gp(with_unit("error", axis_u)) + "\n";
          b += i + 1 == n ? "  set xlabel 'time (s)'\n" : "  unset xlabel\n";
          b += "  plot " + gp(trial_file("trial", r.trial)) + " skip 1 using " + std::to_string(t) + ":" +
               std::to_string(e) + " with lines ls " + std::to_string(i % 4 + 1) + " notitle\n";
        }
        b += "  unset multiplot\n";
        f.note = "Each panel has its own error scale.";
        figs.push_back(f);
      }
    }
    if (last && last_shape.rows > 0) {
      struct Part {
        const char* prefix;
        const char* title;
      };
      // Figure 3.12's order: X_RBF, X_ILC, feedback, feedforward.
      const Part parts[] = {{"x_rbf_", "x_RBF: RBF network's adjustment of the reference"},
                            {"x_ilc_", "x_ILC: ILC's adjustment of the reference"},
                            {"feedback_", "feedback controller output"},
                            {"feedforward_", "feedforward controller output"}};
      std::vector<std::pair<int, const Part*>> drawn;
      std::vector<std::string> zero;
      for (const auto& p : parts) {
        const int c = last_shape.index(p.prefix);
        if (c == 0) continue;
        if (last_shape.nonzero[static_cast<std::size_t>(c - 1)]) {
          drawn.emplace_back(c, &p);
        } else {
          zero.push_back(last_shape.columns[static_cast<std::size_t>(c - 1)]);
        }
      }
      const int t = last_shape.index("time_s");
      if (!drawn.empty() && t > 0) {
        int rows = 1, cols = 1;
        layout(static_cast<int>(drawn.size()), rows, cols);
        Figure f{"learned_signals", "Parts of the control of trial " + std::to_string(last->trial), "",
                 900, rows == 1 ? 450 : 320 * rows, ""};
        std::string& b = f.body;
        b += "  set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " title " +
             gp(title_head + "parts of the control, trial " + std::to_string(last->trial)) + "\n";
        b += "  set lmargin 12\n  set rmargin 3\n  set xlabel 'time (s)'\n  unset key\n" +
             time_axis(last_shape, cols == 1 ? 10 : 5);
        int i = 0;
        for (const auto& [c, p] : drawn) {
          const std::string col = last_shape.columns[static_cast<std::size_t>(c - 1)];
          const std::string raw = col.substr(std::string(p->prefix).size());
          const std::string cu = raw == "1" ? "plant output units" : pretty_unit(raw);
          b += "  set title " + gp(p->title) + "\n  set ylabel " + gp(with_unit(col.substr(0, std::string(p->prefix).size() - 1), cu)) + "\n";
          b += "  plot " + gp(trial_file("trial", last->trial)) + " skip 1 using " + std::to_string(t) + ":" +
               std::to_string(c) + " with lines ls " + std::to_string(i++ % 4 + 1) + " notitle\n";
        }
        b += "  unset multiplot\n";
        if (!zero.empty()) {
          f.note = "All zero in trial " + std::to_string(last->trial) + ", not drawn:";
          for (const auto& z : zero) f.note += " " + z;
          f.note += ".";
        }
        figs.push_back(f);
      }
    }
    // Figure 2.11: the online estimates over the last trial that has them.
    std::string est_file;
    for (auto it = trials.rbegin(); it != trials.rend() && est_file.empty(); ++it) {
      if (is_file(dir + "/" + trial_file("estimates", it->trial))) est_file = trial_file("estimates", it->trial);
    }
    std::vector<std::pair<std::string, std::string>> final_estimates;  // name, value with unit
    if (!est_file.empty()) {
      const CsvShape es = scan_csv(dir + "/" + est_file);
      const int t = es.index("time_s");
      const int n = static_cast<int>(es.columns.size()) - 1;
      if (t == 1 && n > 0 && es.rows > 0) {
        const auto fe = sum.find("final_estimates");
        int rows = 1, cols = 1;
        layout(n, rows, cols);
        const std::string trial_no = est_file.substr(10, est_file.size() - 14);
        Figure f{"estimates", "Online estimates over trial " + std::to_string(std::atoi(trial_no.c_str())), "",
                 900, rows == 1 ? 450 : 320 * rows, ""};
        std::string& b = f.body;
        b += "  set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " title " +
             gp(title_head + "online estimates, trial " + std::to_string(std::atoi(trial_no.c_str()))) + "\n";
        b += "  set lmargin 12\n  set rmargin 3\n  set xlabel 'time (s)'\n  unset key\n" +
             time_axis(es, cols == 1 ? 10 : 5);
        for (int c = 2; c <= n + 1; ++c) {
          const std::string col = es.columns[static_cast<std::size_t>(c - 1)];
          const auto [name, cu] = estimate_name_unit(col);
          std::string title = "estimate of " + name;
          if (fe != sum.end() && fe->is_object() && fe->contains(col) && (*fe)[col].is_number()) {
            const double v = (*fe)[col].get<double>();
            title += ": final " + fmt("%.5g", v) + (cu.empty() ? "" : " " + cu);
            final_estimates.emplace_back(name, fmt("%.6g", v) + unit_suffix(cu));
          }
          b += "  set title " + gp(title) + "\n  set ylabel " + gp(with_unit(name, cu)) + "\n";
          b += "  plot " + gp(est_file) + " skip 1 using 1:" + std::to_string(c) + " with lines ls " +
               std::to_string((c - 2) % 4 + 1) + " notitle\n";
        }
        b += "  unset multiplot\n";
        figs.push_back(f);
      }
    }

    // Figure 4.10: the PID tuner's step responses, PID1 and the tuned PID, on the same
    // set-point sequence (its last two trials).
    if (is_file(dir + "/pid_tuning.json") && trials.size() >= 2) {
      const int tuned = trials.back().trial, pid1 = tuned - 1;
      const CsvShape a = scan_csv(dir + "/" + trial_file("trial", pid1));
      const int t = a.index("time_s"), ref = a.index("reference_"), pos = a.index("position_");
      if (t > 0 && ref > 0 && pos > 0 && is_file(dir + "/" + trial_file("trial", tuned))) {
        const std::string col = a.columns[static_cast<std::size_t>(pos - 1)];
        const std::string pu = pretty_unit(col.substr(std::string("position_").size()));
        Figure f{"step_response", "Step changes in set-point: PID1 and the tuned PID (Figure 4.10)", "", 900, 500, ""};
        std::string& b = f.body;
        b += "  set title " + gp(title_head + "step response, PID1 (trial " + std::to_string(pid1) + ") and tuned PID (trial " +
                                 std::to_string(tuned) + ")") + "\n";
        b += "  set xlabel 'time (s)'\n  set ylabel " + gp(with_unit("position", pu)) + "\n  set key bottom right\n" +
             time_axis(a, 10);
        b += "  plot " + gp(trial_file("trial", pid1)) + " skip 1 using " + std::to_string(t) + ":" + std::to_string(ref) +
             " with lines ls 4 title 'set-point', \\\n       " + gp(trial_file("trial", pid1)) + " skip 1 using " +
             std::to_string(t) + ":" + std::to_string(pos) + " with lines ls 2 title 'PID1', \\\n       " +
             gp(trial_file("trial", tuned)) + " skip 1 using " + std::to_string(t) + ":" + std::to_string(pos) +
             " with lines ls 1 title 'tuned PID'\n";
        f.note = "Rise, settling and overshoot of each step are in pid_tuning.json.";
        figs.push_back(f);
      }
    }

    // ------------------------------------------------ draw them
    std::vector<const Figure*> drawn;
    bool gnuplot_missing = false;
    if (!figs.empty()) {
      std::string script =
          "# Iterum's report plots. Redraw them all: cd into this directory, then `gnuplot report.gp`;\n"
          "# one: gnuplot -e \"fig='convergence'\" report.gp\n"
          "if (!exists('fig')) fig = 'all'\n"
          "if (!exists('prefix')) prefix = ''\n"
          "if (!exists('use_cairo')) use_cairo = strstrt(GPVAL_TERMINALS, 'pngcairo') > 0\n";
      for (const auto& f : figs) script += figure_block(f);
      write_file_atomically(dir + "/report.gp", script);
      const std::string exe = find_executable(in.gnuplot_executable);
      if (exe.empty()) {
        gnuplot_missing = true;
        warn(kMissingGnuplot);
      } else {
        const std::string prefix = ".report-tmp" + std::to_string(::getpid()) + "-";
        bool all = true;
        for (const auto& f : figs) {
          const std::string why = run_gnuplot(exe, dir, "prefix='" + prefix + "'; fig='" + f.name + "'", "report.gp");
          bool ok = why.empty();
          for (const char* ext : {".png", ".svg"}) {
            const std::string tmp = dir + "/" + prefix + f.name + ext;
            if (ok && is_file(tmp) && fs::file_size(tmp, ec) > 0) {
              fs::rename(tmp, dir + "/" + f.name + ext, ec);
              if (ec) ok = false;
            } else {
              ok = false;
            }
            fs::remove(tmp, ec);  // what a failed run left behind
          }
          if (ok) {
            drawn.push_back(&f);
            st.plots.push_back(f.name + ".png");
            st.plots.push_back(f.name + ".svg");
          } else {
            all = false;
            warn("iterum: report: plot " + f.name + " not drawn: " + (why.empty() ? "gnuplot wrote no file" : why));
          }
        }
        st.plotted = all;
      }
    }

    // ------------------------------------------------ the report's text, Markdown and HTML alike
    const Machine m = machine();
    char written[64] = {};
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    ::localtime_r(&now, &tm);
    std::strftime(written, sizeof written, "%Y-%m-%d %H:%M:%S %Z", &tm);
    std::vector<std::pair<std::string, std::string>> facts;  // label, value (plain text)
    facts.emplace_back("experiment", experiment.empty() ? "unknown" : experiment);
    if (!status.empty()) facts.emplace_back("status", status);
    facts.emplace_back("config", (config_file.empty() ? std::string("unknown") : config_file) +
                                     (is_file(dir + "/config.yaml") ? " (as run: config.yaml)" : ""));
    facts.emplace_back("mode", mode.empty() ? "unknown" : mode);
    facts.emplace_back("timing", timing.empty() ? "unknown" : timing);
    facts.emplace_back("trials", std::to_string(trials.size()) +
                                     (planned >= 0 ? " of " + std::to_string(planned) + " planned" : ""));
    if (h > 0) {
      facts.emplace_back("sampling", fmt("%g", h * 1e3) + " ms (" + fmt("%g", 1.0 / h) + " Hz), " +
                                         std::to_string(samples) + " samples per trial");
    }
    if (wall >= 0) {
      std::string w = fmt("%.3f", wall) + " s";
      double per = 0;
      int known = 0;
      for (const auto& r : trials) {
        if (r.wall_s >= 0) {
          per += r.wall_s;
          ++known;
        }
      }
      if (known) w += ", " + fmt("%.3f", per / known) + " s per trial on average";
      facts.emplace_back("wall time", w);
    }
    facts.emplace_back("machine", m.host + ", " + std::to_string(m.cpus) + " CPUs (nproc), " + m.cpu +
                                      (m.system.empty() ? "" : ", " + m.system));
    facts.emplace_back("report written", written);

    const std::string eu = u.empty() ? "" : " (" + u + ")";
    const bool has_wall = std::any_of(trials.begin(), trials.end(), [](const TrialRow& r) { return r.wall_s >= 0; });
    std::vector<std::string> thead{"trial", "e_max" + eu, "e_rms" + eu, "lag (trials)", "held actuations"};
    if (has_wall) thead.push_back("wall time (s)");
    std::vector<std::vector<std::string>> trows;
    for (const auto& r : trials) {
      std::vector<std::string> row{std::to_string(r.trial), fmt("%.6g", r.e_max), fmt("%.6g", r.e_rms),
                                   std::to_string(r.lag), std::to_string(r.held)};
      if (has_wall) row.push_back(r.wall_s >= 0 ? fmt("%.3f", r.wall_s) : "");
      trows.push_back(row);
    }
    std::vector<std::vector<std::string>> frows;
    for (const auto& f : in.thesis_figures) {
      const std::string fu = f.unit.empty() ? "" : " " + pretty_unit(f.unit);
      std::string diff = "n/a (thesis 0)";
      if (f.thesis != 0.0 && std::isfinite(f.thesis) && std::isfinite(f.ours)) {
        diff = fmt("%+.2f %%", (f.ours - f.thesis) / std::abs(f.thesis) * 100.0);
      }
      frows.push_back({f.label, fmt("%.6g", f.thesis) + fu, fmt("%.6g", f.ours) + fu, diff, f.verdict, f.note});
    }
    const std::string no_plots =
        figs.empty()         ? "No plots: the directory has no trial data."
        : gnuplot_missing    ? "No plots: gnuplot was not found (Debian: `apt-get install gnuplot-nox`)."
        : drawn.size() < figs.size() ? "Some plots could not be drawn (see the warnings on stderr)."
                                     : "";
    const std::string unit_note =
        unit == "1" ? "Errors in the plant's own output unit." : u.empty() ? "" : "Errors in " + u + ".";

    // Markdown.
    std::string out = "# Run report: " + md(experiment.empty() ? dir : experiment) + "\n\n";
    out += "| | |\n|---|---|\n";
    for (const auto& [k, v] : facts) {
      std::string val = md(v);
      if (k == "config" && is_file(dir + "/config.yaml")) {
        val = "`" + md(config_file.empty() ? "unknown" : config_file) + "` (as run: [config.yaml](config.yaml))";
      }
      out += "| " + k + " | " + val + " |\n";
    }
    auto md_table = [&](const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows,
                        bool first_left) {
      std::string t = "|";
      for (const auto& c : head) t += " " + md(c) + " |";
      t += "\n|";
      for (std::size_t i = 0; i < head.size(); ++i) t += i == 0 && first_left ? "---|" : "---:|";
      t += "\n";
      for (const auto& r : rows) {
        t += "|";
        for (const auto& c : r) t += " " + md(c) + " |";
        t += "\n";
      }
      return t;
    };
    if (!in.convergence.empty()) {
      out += "\n## Convergence check (`iterum check`)\n\n";
      for (const auto& l : in.convergence) out += "- " + md(l) + "\n";
    }
    if (!frows.empty()) {
      out += "\n## Thesis vs ours\n\n" +
             md_table({"figure", "thesis", "ours", "difference", "verdict", "why"}, frows, true) +
             "\nDifference: (ours − thesis) / |thesis|.\n";
    }
    out += "\n## Per trial\n\n";
    if (!unit_note.empty()) out += unit_note + " ";
    out += "lag: trials between the record learned from and the trial, minus one; held: actuations the plant "
           "held because they came late (real time).\n\n";
    out += trows.empty() ? "No trial finished.\n" : md_table(thead, trows, false);
    if (!final_estimates.empty()) {
      out += "\nFinal estimates:";
      for (std::size_t i = 0; i < final_estimates.size(); ++i) {
        out += (i ? ", " : " ") + final_estimates[i].first + " = " + final_estimates[i].second;
      }
      out += ".\n";
    }
    out += "\n## Plots\n\n";
    if (!no_plots.empty()) out += no_plots + "\n\n";
    for (const Figure* f : drawn) {
      out += "### " + f->caption + "\n\n![" + f->caption + "](" + f->name + ".png)\n\n";
      if (!f->note.empty()) out += f->note + " ";
      out += "[SVG](" + f->name + ".svg)\n\n";
    }
    if (!figs.empty()) {
      out += gnuplot_missing ? "With gnuplot installed, `gnuplot report.gp` in this directory draws them.\n"
                             : "The plots are drawn by `report.gp`: `gnuplot report.gp` in this directory redraws them.\n";
    }
    write_file_atomically(dir + "/report.md", out);

    // HTML, the PNGs embedded.
    auto html_table = [&](const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows,
                          bool first_left) {
      std::string t = "<table>\n<tr>";
      for (const auto& c : head) t += "<th>" + html(c) + "</th>";
      t += "</tr>\n";
      for (const auto& r : rows) {
        t += "<tr>";
        for (std::size_t i = 0; i < r.size(); ++i) {
          t += std::string(i == 0 && first_left ? "<td class=\"l\">" : "<td>") + html(r[i]) + "</td>";
        }
        t += "</tr>\n";
      }
      return t + "</table>\n";
    };
    const std::string name = html(experiment.empty() ? dir : experiment);
    std::string hp = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Run report: " +
                     name + "</title>\n<style>\n"
                     "body{font-family:sans-serif;max-width:960px;margin:2em auto;padding:0 1em;color:#222}\n"
                     "table{border-collapse:collapse;margin:1em 0}\n"
                     "th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}\n"
                     "th{background:#f2f2f2}td.l,table.facts td{text-align:left}\n"
                     "img{max-width:100%;height:auto;border:1px solid #ddd}\n"
                     "code{background:#f4f4f4;padding:0 .2em}\n</style>\n</head>\n<body>\n";
    hp += "<h1>Run report: " + name + "</h1>\n<table class=\"facts\">\n";
    for (const auto& [k, v] : facts) {
      std::string val = html(v);
      if (k == "config" && is_file(dir + "/config.yaml")) {
        val = "<code>" + html(config_file.empty() ? "unknown" : config_file) +
              "</code> (as run: <a href=\"config.yaml\">config.yaml</a>)";
      }
      hp += "<tr><th>" + html(k) + "</th><td>" + val + "</td></tr>\n";
    }
    hp += "</table>\n";
    if (!in.convergence.empty()) {
      hp += "<h2>Convergence check</h2>\n<ul>\n";
      for (const auto& l : in.convergence) hp += "<li>" + html(l) + "</li>\n";
      hp += "</ul>\n";
    }
    if (!frows.empty()) {
      hp += "<h2>Thesis vs ours</h2>\n" + html_table({"figure", "thesis", "ours", "difference", "verdict", "why"}, frows, true) +
            "<p>Difference: (ours − thesis) / |thesis|.</p>\n";
    }
    hp += "<h2>Per trial</h2>\n<p>" + html(unit_note) + "</p>\n";
    hp += trows.empty() ? "<p>No trial finished.</p>\n" : html_table(thead, trows, false);
    if (!final_estimates.empty()) {
      hp += "<p>Final estimates:";
      for (std::size_t i = 0; i < final_estimates.size(); ++i) {
        hp += (i ? ", " : " ") + html(final_estimates[i].first + " = " + final_estimates[i].second);
      }
      hp += ".</p>\n";
    }
    hp += "<h2>Plots</h2>\n";
    if (!no_plots.empty()) hp += "<p>" + html(replace_all(no_plots, "`", "")) + "</p>\n";
    for (const Figure* f : drawn) {
      hp += "<h3>" + html(f->caption) + "</h3>\n<img alt=\"" + html(f->caption) + "\" width=\"" +
            std::to_string(f->width) + "\" src=\"data:image/png;base64," +
            base64(read_text(dir + "/" + f->name + ".png")) + "\">\n<p>" + html(f->note) + (f->note.empty() ? "" : " ") +
            "<a href=\"" + f->name + ".svg\">SVG</a></p>\n";
    }
    hp += "</body>\n</html>\n";
    write_file_atomically(dir + "/report.html", hp);
    st.written = true;
  } catch (const std::exception& e) {
    warn(std::string("iterum: report not written: ") + e.what());
  } catch (...) {
    warn("iterum: report not written");
  }
  return st;
}

}  // namespace iterum::supervisor
