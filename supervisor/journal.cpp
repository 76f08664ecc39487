#include "supervisor/journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "supervisor/results.hpp"

namespace iterum::supervisor {
namespace fs = std::filesystem;

namespace {
constexpr char kMagic[8] = {'I', 'T', 'R', 'M', 'R', 'E', 'C', '3'};  // 3: axes, applied input

template <class T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void put_vec(std::string& out, const Eigen::VectorXd& v) {
  put<std::int64_t>(out, v.size());
  out.append(reinterpret_cast<const char*>(v.data()), static_cast<std::size_t>(v.size()) * sizeof(double));
}

class Reader {
 public:
  explicit Reader(const std::string& b) : b_(b) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  Eigen::VectorXd vec() {
    const auto n = get<std::int64_t>();
    if (n < 0 || n > (1LL << 32)) throw JournalError("trial record: bad length");
    need(static_cast<std::size_t>(n) * sizeof(double));
    Eigen::VectorXd v(n);
    // An empty vector's data() is null, and memcpy's pointers must not be, even for 0 bytes.
    if (n > 0) std::memcpy(v.data(), b_.data() + pos_, static_cast<std::size_t>(n) * sizeof(double));
    pos_ += static_cast<std::size_t>(n) * sizeof(double);
    return v;
  }
  bool at_end() const { return pos_ == b_.size(); }
  void need(std::size_t k) const {
    if (pos_ + k > b_.size()) throw JournalError("trial record: truncated");
  }

 private:
  const std::string& b_;
  std::size_t pos_ = 0;
};

std::string record_path(const std::string& dir, int trial) {
  char name[32];
  std::snprintf(name, sizeof name, "/trial_%03d.bin", trial);
  return dir + name;
}
}  // namespace

std::string serialize(const roles::TrialData& d) {
  std::string out(kMagic, sizeof kMagic);
  put<std::int32_t>(out, d.trial);
  put<std::int32_t>(out, d.applied_update_trial);
  put<std::int32_t>(out, d.held_actuations);
  put<std::int32_t>(out, d.limits.saturated);
  put<std::int32_t>(out, d.limits.end_stop);
  put<double>(out, d.wall_time_s);
  put<std::int32_t>(out, d.axes);
  for (const auto* v : {&d.reference_m, &d.reference_offset_m, &d.rbf_offset_m, &d.position_m, &d.feedback_V,
                        &d.feedforward_V, &d.control_V, &d.applied_V}) {
    put_vec(out, *v);
  }
  put<std::int64_t>(out, d.estimates.rows());
  put<std::int64_t>(out, d.estimates.cols());
  out.append(reinterpret_cast<const char*>(d.estimates.data()), static_cast<std::size_t>(d.estimates.size()) * sizeof(double));
  return out;
}

roles::TrialData deserialize(const std::string& bytes) {
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw JournalError("trial record: not an Iterum record");
  }
  Reader r(bytes);
  for (std::size_t i = 0; i < sizeof kMagic; ++i) r.get<char>();
  roles::TrialData d;
  d.trial = r.get<std::int32_t>();
  d.applied_update_trial = r.get<std::int32_t>();
  d.held_actuations = r.get<std::int32_t>();
  d.limits.saturated = r.get<std::int32_t>();
  d.limits.end_stop = r.get<std::int32_t>();
  d.wall_time_s = r.get<double>();
  d.axes = r.get<std::int32_t>();
  if (d.axes < 1 || d.axes > 16) throw JournalError("trial record: bad axis count");
  for (auto* v : {&d.reference_m, &d.reference_offset_m, &d.rbf_offset_m, &d.position_m, &d.feedback_V,
                  &d.feedforward_V, &d.control_V, &d.applied_V}) {
    *v = r.vec();
  }
  if (d.position_m.size() % d.axes != 0) throw JournalError("trial record: samples are not a whole number per axis");
  const auto rows = r.get<std::int64_t>();
  const auto cols = r.get<std::int64_t>();
  if (rows < 0 || cols < 0 || cols > 64 || rows > (1LL << 32)) throw JournalError("trial record: bad estimates shape");
  r.need(static_cast<std::size_t>(rows * cols) * sizeof(double));  // before allocating what a bad length asks
  d.estimates.resize(rows, cols);
  for (Eigen::Index j = 0; j < d.estimates.size(); ++j) d.estimates.data()[j] = r.get<double>();
  if (!r.at_end()) throw JournalError("trial record: trailing bytes");
  return d;
}

SupervisorJournal::SupervisorJournal(const std::string& results_dir, std::uint64_t digest, std::uint64_t run_id,
                                     std::uint64_t fresh_run_id)
    : dir_(results_dir + "/state"), run_id_(run_id != 0 ? run_id : fresh_run_id) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw JournalError("cannot create " + dir_ + ": " + ec.message());
  const std::string path = dir_ + "/journal.txt";
  std::ifstream in(path);
  if (!in) {
    append("run " + std::to_string(run_id_) + " " + std::to_string(digest));
    return;
  }
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (n == 1) {
      std::uint64_t id = 0, dg = 0;
      if (word != "run" || !(ls >> id >> dg)) throw JournalError(path + ":1: not a supervisor journal");
      if (dg != digest) {
        throw JournalError(path + ": the results directory holds another experiment (config digest " +
                           std::to_string(dg) + ", ours " + std::to_string(digest) + "): choose another --out");
      }
      if (run_id != 0 && id != run_id) {
        throw JournalError(path + ": the results directory belongs to run " + std::to_string(id) + ", not " +
                           std::to_string(run_id));
      }
      run_id_ = id;
      continue;
    }
    int trial = 0;
    if (!(ls >> trial) || trial < 1 || in.eof()) break;  // a line cut by a crash: the event did not happen
    if (word == "record") {
      events_.push_back({JournalEvent::Kind::kRecord, trial});
    } else if (word == "learn") {
      events_.push_back({JournalEvent::Kind::kLearn, trial});
    } else {
      throw JournalError(path + ":" + std::to_string(n) + ": unknown event '" + word + "'");
    }
  }
}

void SupervisorJournal::append(const std::string& line) {
  const std::string path = dir_ + "/journal.txt";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw JournalError("cannot write " + path + ": " + std::strerror(errno));
  const std::string l = line + "\n";
  const bool ok = ::write(fd, l.data(), l.size()) == static_cast<ssize_t>(l.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) throw JournalError("cannot write " + path + ": " + std::strerror(errno));
}

void SupervisorJournal::record(const roles::TrialData& d) {
  write_file_atomically(record_path(dir_, d.trial), serialize(d));
  append("record " + std::to_string(d.trial));
}

namespace {
std::string law_state_path(const std::string& dir, int trial) {
  char name[32];
  std::snprintf(name, sizeof name, "/law_%03d.bin", trial);
  return dir + name;
}

void write_law_state(const std::string& dir, int trial, const std::vector<double>& law_state) {
  if (law_state.empty()) return;
  std::string bytes(law_state.size() * sizeof(double), '\0');
  std::memcpy(bytes.data(), law_state.data(), bytes.size());
  write_file_atomically(law_state_path(dir, trial), bytes);
}
}  // namespace

void SupervisorJournal::learned(int trial, const std::vector<double>& law_state) {
  write_law_state(dir_, trial, law_state);
  append("learn " + std::to_string(trial));
}

void SupervisorJournal::record_and_learned(const roles::TrialData& d, const std::vector<double>& law_state) {
  write_file_atomically(record_path(dir_, d.trial), serialize(d));
  write_law_state(dir_, d.trial, law_state);
  append("record " + std::to_string(d.trial) + "\nlearn " + std::to_string(d.trial));
}

std::optional<std::vector<double>> SupervisorJournal::law_state(int trial) const {
  std::ifstream in(law_state_path(dir_, trial), std::ios::binary);
  if (!in) return std::nullopt;
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() % sizeof(double) != 0) throw JournalError("damaged " + law_state_path(dir_, trial));
  std::vector<double> state(bytes.size() / sizeof(double));
  if (!state.empty()) std::memcpy(state.data(), bytes.data(), bytes.size());
  return state;
}

bool SupervisorJournal::state_matches(int trial, const std::vector<double>& state) const {
  const auto saved = law_state(trial);
  if (!saved) return true;
  return saved->size() == state.size() && std::memcmp(saved->data(), state.data(), state.size() * sizeof(double)) == 0;
}

roles::TrialData SupervisorJournal::load(int trial) const {
  std::ifstream in(record_path(dir_, trial), std::ios::binary);
  if (!in) throw JournalError("cannot read " + record_path(dir_, trial));
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return deserialize(bytes);
}

std::optional<std::uint64_t> journal_digest(const std::string& results_dir) {
  const std::string path = results_dir + "/state/journal.txt";
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::string word;
  std::uint64_t id = 0, digest = 0;
  if (!(in >> word >> id >> digest) || word != "run") throw JournalError(path + ":1: not a supervisor journal");
  return digest;
}

JournalReplay replay_journal(Experiment& exp, const SupervisorJournal& journal) {
  JournalReplay r;
  r.latest = exp.initial_update();
  for (const auto& e : journal.events()) {
    if (e.kind == JournalEvent::Kind::kRecord) {
      roles::TrialData d = journal.load(e.trial);
      exp.record(d);
      r.last_recorded = e.trial;
      r.records[e.trial] = std::move(d);
      r.learn_pending = true;
    } else {
      const auto it = r.records.find(e.trial);
      if (it == r.records.end()) {
        throw JournalError("the journal learns from trial " + std::to_string(e.trial) + " before recording it");
      }
      std::string why;
      auto u = exp.learn(it->second, e.trial + 1, &why);
      r.latest = u ? std::move(*u) : exp.last_good_update(e.trial + 1);
      r.learn_pending = false;
      // Learning goes forward: no later event learns from this record or an older one, so
      // they are let go (a long run's records would otherwise all be held at once).
      r.records.erase(r.records.begin(), std::next(it));
      // The replay must reach the state the run had (bit for bit): else resuming would
      // continue another run (a different build, a damaged record).
      if (!journal.state_matches(e.trial, exp.law_state())) {
        throw JournalError("replaying the journal does not reproduce the learning law's state after trial " +
                           std::to_string(e.trial) + ": refusing to resume");
      }
    }
  }
  return r;
}

namespace {
constexpr char kControllerMagic[8] = {'I', 'T', 'R', 'M', 'C', 'T', 'L', '1'};
}  // namespace

ControllerJournal::ControllerJournal(const std::string& dir, std::uint64_t run_id) : dir_(dir), run_id_(run_id) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw JournalError("cannot create " + dir_ + ": " + ec.message());
}

std::string ControllerJournal::path(int trial) const {
  char name[40];
  std::snprintf(name, sizeof name, "/controller_%03d.bin", trial);
  return dir_ + name;
}

void ControllerJournal::completed(int trial, const roles::LearningUpdate& u, const Eigen::VectorXd& position_m) {
  std::string out(kControllerMagic, sizeof kControllerMagic);
  put<std::uint64_t>(out, run_id_);
  put<std::int32_t>(out, trial);
  put<std::int32_t>(out, u.apply_to_trial);
  put<std::int32_t>(out, u.based_on_trial);
  for (const auto* v : {&u.reference_offset_m, &u.feedforward_V, &u.pid_gains, &u.reference_m, &position_m}) put_vec(out, *v);
  write_file_atomically(path(trial), out);
}

bool ControllerJournal::has(int trial) const { return fs::exists(path(trial)); }

void ControllerJournal::load(int trial, roles::LearningUpdate& u, Eigen::VectorXd& position_m) const {
  std::ifstream in(path(trial), std::ios::binary);
  if (!in) throw JournalError("cannot read " + path(trial));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < sizeof kControllerMagic || std::memcmp(bytes.data(), kControllerMagic, sizeof kControllerMagic) != 0) {
    throw JournalError(path(trial) + ": not a controller journal entry");
  }
  Reader r(bytes);
  for (std::size_t i = 0; i < sizeof kControllerMagic; ++i) r.get<char>();
  if (r.get<std::uint64_t>() != run_id_) throw JournalError(path(trial) + ": of another run");
  if (r.get<std::int32_t>() != trial) throw JournalError(path(trial) + ": holds another trial");
  u.apply_to_trial = r.get<std::int32_t>();
  u.based_on_trial = r.get<std::int32_t>();
  for (auto* v : {&u.reference_offset_m, &u.feedforward_V, &u.pid_gains, &u.reference_m, &position_m}) *v = r.vec();
  if (!r.at_end()) throw JournalError(path(trial) + ": trailing bytes");
}

}  // namespace iterum::supervisor
