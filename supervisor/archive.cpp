#include "supervisor/archive.hpp"

#include <matio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <stdexcept>

#include "core/text.hpp"
#include "supervisor/results.hpp"
#include "supervisor/run_reader.hpp"

namespace iterum::supervisor {
namespace {
namespace fs = std::filesystem;

// The tables of a run beside trials.csv, each a struct of its columns when present.
const char* const kTables[] = {"trials", "timing", "convergence_condition", "ripple_spectrum"};

// MATLAB's char is UTF-16 (what MATLAB itself writes in a v7.3 file); the files are UTF-8.
std::vector<std::uint16_t> utf16(const std::string& s) {
  std::vector<std::uint16_t> out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    const int extra = b < 0x80 ? 0 : (b >> 5) == 6 ? 1 : (b >> 4) == 14 ? 2 : (b >> 3) == 30 ? 3 : -1;
    char32_t c = extra == 0 ? b : extra == 1 ? b & 0x1F : extra == 2 ? b & 0x0F : b & 0x07;
    bool ok = extra >= 0 && i + static_cast<std::size_t>(extra) < s.size();
    for (int k = 1; ok && k <= extra; ++k) {
      const auto n = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      ok = (n >> 6) == 2;
      c = (c << 6) | (n & 0x3F);
    }
    if (!ok) {  // a byte that starts no UTF-8 character: U+FFFD, and on with the next byte
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    i += static_cast<std::size_t>(extra) + 1;
    if (c >= 0x10000) {  // a surrogate pair
      c -= 0x10000;
      out.push_back(static_cast<std::uint16_t>(0xD800 + (c >> 10)));
      out.push_back(static_cast<std::uint16_t>(0xDC00 + (c & 0x3FF)));
    } else {
      out.push_back(static_cast<std::uint16_t>(c));
    }
  }
  return out;
}

// A matio variable, freed unless handed to a struct (release()).
using Var = std::unique_ptr<matvar_t, decltype(&Mat_VarFree)>;

// Numbers and text that outlive the variables pointing at them (MAT_F_DONT_COPY_DATA):
// a variable is written before its store goes.
struct Store {
  std::vector<std::vector<double>> numbers;
  std::vector<std::vector<std::uint16_t>> chars;
};

Var double_matrix(Store& st, std::vector<double> v, std::size_t rows, std::size_t cols) {
  st.numbers.push_back(std::move(v));
  std::size_t dims[2] = {rows, cols};
  return Var(Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, rows * cols > 0 ? st.numbers.back().data() : nullptr,
                           MAT_F_DONT_COPY_DATA),
             &Mat_VarFree);
}

// A char matrix, a row per string, padded with spaces (MATLAB: cellstr(m)); one string: 1 x n.
Var char_matrix(Store& st, const std::vector<std::string>& rows) {
  std::vector<std::vector<std::uint16_t>> u;
  std::size_t width = 0;
  for (const auto& r : rows) {
    u.push_back(utf16(r));
    width = std::max(width, u.back().size());
  }
  std::vector<std::uint16_t> m(rows.size() * width, ' ');
  for (std::size_t i = 0; i < u.size(); ++i) {
    for (std::size_t j = 0; j < u[i].size(); ++j) m[j * rows.size() + i] = u[i][j];  // column-major
  }
  st.chars.push_back(std::move(m));
  std::size_t dims[2] = {width ? rows.size() : 0, width};
  return Var(Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT16, 2, dims, width ? st.chars.back().data() : nullptr,
                           MAT_F_DONT_COPY_DATA),
             &Mat_VarFree);
}

// A 1 x 1 struct of `fields`, in their order.
Var make_struct(std::vector<std::pair<std::string, Var>> fields) {
  std::vector<const char*> names;
  for (const auto& f : fields) names.push_back(f.first.c_str());
  names.push_back(nullptr);
  const std::size_t dims[2] = {1, 1};
  Var s(Mat_VarCreateStruct2(nullptr, 2, dims, names.data()), &Mat_VarFree);
  if (!s) throw std::runtime_error("matio: cannot create a struct");
  for (auto& f : fields) Mat_VarSetStructFieldByName(s.get(), f.first.c_str(), 0, f.second.release());
  return s;
}

// Headers and units of each group, for the columns and units structs.
struct Names {
  std::vector<std::pair<std::string, std::vector<std::string>>> groups;
};

// A struct of one field per header, each value from `column(i)`.
template <typename Column>
Var columns_struct(const std::vector<std::string>& headers, Column column) {
  std::vector<std::pair<std::string, Var>> fields;
  std::vector<std::string> taken;
  for (std::size_t i = 0; i < headers.size(); ++i) {
    taken.push_back(field_name(headers[i], taken));
    fields.emplace_back(taken.back(), column(i));
  }
  return make_struct(std::move(fields));
}

class MatFile {
 public:
  explicit MatFile(std::string path) : path_(std::move(path)) {
    mat_ = Mat_CreateVer(path_.c_str(), nullptr, MAT_FT_MAT73);
    if (!mat_) throw std::runtime_error("cannot write " + path_ + " (matio, MAT 7.3)");
  }
  ~MatFile() {
    if (mat_) Mat_Close(mat_);
  }
  void write(const std::string& name, Var v) {
    if (!v) throw std::runtime_error("cannot write " + path_ + ": matio cannot make " + name);
    v->name = strdup(name.c_str());  // freed by Mat_VarFree
    // Uncompressed: zlib saves 40 % of the file at 3-4 times the write time (README).
    if (Mat_VarWrite(mat_, v.get(), MAT_COMPRESSION_NONE) != 0) {
      throw std::runtime_error("cannot write " + path_ + ": variable " + name);
    }
  }
  void close() {
    const int rc = Mat_Close(mat_);
    mat_ = nullptr;
    if (rc != 0) throw std::runtime_error("cannot write " + path_ + " (closing it)");
  }

 private:
  std::string path_;
  mat_t* mat_ = nullptr;
};

// Per-trial files <stem>_NNN.csv by group (trial_NNN.csv: "signals"), by trial number.
std::map<std::string, std::map<int, std::string>> per_trial_files(const std::string& dir) {
  static const std::regex pattern(R"(([A-Za-z][A-Za-z0-9_]*?)_([0-9]{3,})\.csv)");
  std::map<std::string, std::map<int, std::string>> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file(ec) || !std::regex_match(name, m, pattern)) continue;
    const std::string group = m[1] == "trial" ? "signals" : m[1].str();
    const int trial = std::atoi(m[2].str().c_str());
    if (trial >= 1) out[group][trial] = e.path().string();
  }
  return out;
}

// One group of per-trial files: per column a samples x trials matrix (column t = trial t).
void write_signals(MatFile& mat, const std::string& group, const std::map<int, std::string>& files, Names& names) {
  std::vector<std::string> headers;  // the union, in order of first appearance
  struct File {
    std::vector<std::size_t> column;  // the file's columns' places in `headers`
    std::vector<std::vector<double>> values;
  };
  std::map<int, File> read;
  std::size_t samples = 0;
  for (const auto& [trial, path] : files) {
    std::ifstream in(path);
    std::string head;
    std::getline(in, head);
    File f;
    std::vector<int> cols;
    for (const auto& h : text::split(head, ',')) {
      const auto it = std::find(headers.begin(), headers.end(), h);
      f.column.push_back(static_cast<std::size_t>(it - headers.begin()));
      if (it == headers.end()) headers.push_back(h);
      cols.push_back(static_cast<int>(cols.size()) + 1);
    }
    f.values = read_columns(path, cols, 1);
    samples = std::max(samples, f.values.empty() ? 0 : f.values.front().size());
    read[trial] = std::move(f);
  }
  const std::size_t trials = static_cast<std::size_t>(files.rbegin()->first);
  Store st;
  mat.write(group, columns_struct(headers, [&](std::size_t c) {
              std::vector<double> m(samples * trials, NAN);
              for (const auto& [trial, f] : read) {
                for (std::size_t j = 0; j < f.column.size(); ++j) {
                  if (f.column[j] != c) continue;
                  const auto& v = f.values[j];
                  std::copy(v.begin(), v.end(), m.begin() + static_cast<long>((static_cast<std::size_t>(trial) - 1) * samples));
                }
              }
              return double_matrix(st, std::move(m), samples, trials);
            }));
  names.groups.emplace_back(group, headers);
}

// A table (trials.csv, ...): per column a rows x 1 vector, or a char matrix when a field of
// it is not a number (the rollout column).
void write_table(MatFile& mat, const std::string& group, const std::string& path, Names& names) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return;
  const auto headers = text::split(line, ',');
  std::vector<std::vector<std::string>> fields(headers.size());
  while (std::getline(in, line)) {
    const auto f = text::split(line, ',');
    for (std::size_t c = 0; c < headers.size(); ++c) fields[c].push_back(c < f.size() ? f[c] : "");
  }
  Store st;
  mat.write(group, columns_struct(headers, [&](std::size_t c) {
              std::vector<double> v;
              for (const auto& s : fields[c]) {
                char* end = nullptr;
                const double x = std::strtod(s.c_str(), &end);
                if (s.empty() || *end != '\0') return char_matrix(st, fields[c]);
                v.push_back(x);
              }
              const std::size_t rows = v.size();
              return double_matrix(st, std::move(v), rows, 1);
            }));
  names.groups.emplace_back(group, headers);
}

// summary.json's learning-guard events: .trial (learned from) and .reason.
void write_guard_events(MatFile& mat, const std::string& summary) {
  std::vector<double> trial;
  std::vector<std::string> reason;
  try {
    const auto j = nlohmann::json::parse(summary);
    for (const auto& e : j.at("learning_guard").at("events")) {
      trial.push_back(e.value("trial", 0));
      reason.push_back(e.value("reason", ""));
    }
  } catch (const std::exception&) {  // no summary (a supervisor that died): no events known
  }
  Store st;
  const std::size_t n = trial.size();
  std::vector<std::pair<std::string, Var>> fields;
  fields.emplace_back("trial", double_matrix(st, std::move(trial), n, 1));
  fields.emplace_back("reason", char_matrix(st, reason));
  mat.write("learning_guard", make_struct(std::move(fields)));
}

}  // namespace

std::string unit_of(const std::string& header) {
  static const std::set<std::string> words = {"s",  "ms", "us",  "um", "mm",  "m", "V",   "A", "N", "Hz",
                                               "rad", "kg", "ohm", "H",  "W",   "per", "s2", "1"};
  const auto parts = text::split(header, '_');
  std::size_t first = parts.size();  // of the unit's words
  while (first > 1 && words.count(parts[first - 1])) --first;
  std::string unit;
  for (std::size_t i = first; i < parts.size(); ++i) unit += (unit.empty() ? "" : "_") + parts[i];
  return unit;
}

std::string field_name(const std::string& header, const std::vector<std::string>& taken) {
  std::string n;
  for (char c : header) n += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  if (n.empty() || !std::isalpha(static_cast<unsigned char>(n[0]))) n = "x" + n;
  n = n.substr(0, 63);
  const std::string base = n;
  for (int k = 2; std::find(taken.begin(), taken.end(), n) != taken.end(); ++k) {
    const std::string suffix = "_" + std::to_string(k);
    n = base.substr(0, 63 - suffix.size()) + suffix;
  }
  return n;
}

void write_archive(const std::string& dir) {
  const std::string path = dir + "/" + kArchiveFile;
  const std::string tmp = temporary_path(path);
  try {
    MatFile mat(tmp);
    Names names;
    {
      Store st;
      mat.write("archive_version", double_matrix(st, {1.0}, 1, 1));
      mat.write("config_yaml", char_matrix(st, {read_text_file(dir + "/config.yaml")}));
    }
    const std::string summary = read_text_file(dir + "/summary.json");
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {  // summary.json and the law's own (pid_tuning.json)
      if (!e.is_regular_file(ec) || e.path().extension() != ".json") continue;
      Store st;
      mat.write(field_name(e.path().stem().string() + "_json", {}), char_matrix(st, {read_text_file(e.path().string())}));
    }
    write_guard_events(mat, summary);
    for (const auto& [group, files] : per_trial_files(dir)) write_signals(mat, group, files, names);
    for (const char* t : kTables) {
      const std::string file = dir + "/" + t + ".csv";
      if (fs::is_regular_file(file, ec)) write_table(mat, t, file, names);
    }
    if (!names.groups.empty()) {
      Store st;
      std::vector<std::pair<std::string, Var>> columns, units;
      for (const auto& [group, headers] : names.groups) {
        std::vector<std::string> u;
        for (const auto& h : headers) u.push_back(unit_of(h));
        columns.emplace_back(group, char_matrix(st, headers));
        units.emplace_back(group, char_matrix(st, u));
      }
      mat.write("columns", make_struct(std::move(columns)));
      mat.write("units", make_struct(std::move(units)));
    }
    mat.close();
    rename_into_place(tmp, path);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

}  // namespace iterum::supervisor
