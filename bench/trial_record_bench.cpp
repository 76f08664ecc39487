// Trial-record delivery (issue "Performance", part 4): one iterum::msg::TrialRecord per
// trial, controller -> supervisor, between two processes, with the project's participant
// and kTrialData QoS (RELIABLE, KEEP_ALL 16, synchronous publishing; 4 MiB UDP buffers and
// an 8 MB shared-memory segment from participant_qos). Method and figures: BENCHMARKS.md.
//
//   trial_record_bench --domain 203 [--records 50] [--samples 15000,60000]
//                      [--transports shm_udp,udp] [--qos project,volatile] [--out FILE.csv|.json]
//
// The program forks and execs itself with --reader for every (QoS, transport, N). QoS
// "project" is iterum::dds::Participant with writer_qos/reader_qos(kTrialData) as they are
// (TRANSIENT_LOCAL since the supervisor journal: the writer keeps the last 16 records for a
// restarted supervisor); "volatile" is the same with durability VOLATILE on both ends, to
// show what keeping them costs. The record
// carries 7 channels of N doubles (reference_m ... control_V, as the controller fills
// them; no parameter estimates), so 7 x 8 x N bytes: 840 KB at N = 15000, 3.36 MB at
// N = 60000. The writer (iterum::dds::Participant "controller") sends a record, waits for
// its acknowledgement, pauses 20 ms, sends the next. The reader (Participant "supervisor")
// waits as the supervisor does (take, else wait_for_unread_message up to 0.1 s).
// Delivery time = steady_clock (CLOCK_MONOTONIC, one clock for every process of the host)
// from just before write() on the writer, carried in the record's wall_time_s, to the return
// of take() on the reader: serialisation, transport, reassembly, deserialisation. Also
// reported: the time write() blocks (synchronous publishing sends every fragment inside
// write()) and write -> acknowledged. The first 2 records are a warm-up (the history's
// buffers grow to the record's size then); the first one's delivery time is shown apart.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <memory>

#include "bench/child_process.hpp"
#include "core/config.hpp"
#include "components/dds.hpp"
#include "components/qos.hpp"
#include "iterumPubSubTypes.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace msg = iterum::msg;
using iterum::dds::TopicKind;
using Clock = std::chrono::steady_clock;

constexpr int kWarmup = 2;
// kTrialData's history depth (qos.cpp): with TRANSIENT_LOCAL the writer keeps the last 16
// records, so records 1-16 each take a fresh payload buffer and later ones reuse one.
constexpr unsigned kHistory = 16;
constexpr double kRecordTimeoutS = 30.0;
constexpr double kMatchTimeoutS = 20.0;

double now_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

iterum::config::DdsConfig dds_config(int domain, const std::string& transport) {
  iterum::config::DdsConfig cfg;
  cfg.domain_id = domain;
  if (transport == "shm_udp") {
    cfg.transport = iterum::config::Transport::kSharedMemoryAndUdp;
  } else if (transport == "udp") {
    cfg.transport = iterum::config::Transport::kUdp;
  } else {
    throw std::runtime_error("unknown transport " + transport);
  }
  return cfg;
}

struct Stats {
  std::size_t n = 0;
  double median = NAN, max = NAN, min = NAN;
};

Stats stats_of(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.max = v.back();
  s.min = v.front();
  return s;
}

// ---- endpoints ---------------------------------------------------------------------------

// "project": iterum::dds::Participant and writer_qos/reader_qos(kTrialData) as they are.
// "volatile": the same participant QoS and kTrialData QoS, built as dds.cpp builds them, but
// durability VOLATILE on both ends: what the records had before they were made
// TRANSIENT_LOCAL (kept for a restarted supervisor), to measure what that costs.
class Endpoint {
 public:
  Endpoint(const std::string& qos, const iterum::config::DdsConfig& cfg, const std::string& role, bool writer) {
    if (qos == "project") {
      part_ = std::make_unique<iterum::dds::Participant>(cfg, role);
      if (writer) w_ = part_->writer<msg::TrialRecordPubSubType>(iterum::dds::kTrialRecordTopic, TopicKind::kTrialData);
      else r_ = part_->reader<msg::TrialRecordPubSubType>(iterum::dds::kTrialRecordTopic, TopicKind::kTrialData);
      return;
    }
    if (qos != "volatile") throw std::runtime_error("unknown --qos " + qos + " (project or volatile)");
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    raw_ = factory->create_participant(static_cast<fdds::DomainId_t>(cfg.domain_id),
                                       iterum::dds::participant_qos(cfg, "iterum " + role, role));
    if (!raw_) throw std::runtime_error("cannot create a participant");
    fdds::TypeSupport ts(new msg::TrialRecordPubSubType());
    ts.register_type(raw_);
    auto* topic = raw_->create_topic(iterum::dds::kTrialRecordTopic, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (writer) {
      fdds::DataWriterQos q = iterum::dds::writer_qos(TopicKind::kTrialData);
      q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
      auto* dw = raw_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(topic, q);
      if (!dw) throw std::runtime_error("cannot create the writer");
      w_ = iterum::dds::Writer<msg::TrialRecord>(dw);
    } else {
      fdds::DataReaderQos q = iterum::dds::reader_qos(TopicKind::kTrialData);
      q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
      auto* dr = raw_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(topic, q);
      if (!dr) throw std::runtime_error("cannot create the reader");
      r_ = iterum::dds::Reader<msg::TrialRecord>(dr);
    }
  }
  ~Endpoint() {
    if (raw_) {
      raw_->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(raw_);
    }
  }
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;
  iterum::dds::Writer<msg::TrialRecord>& writer() { return w_; }
  iterum::dds::Reader<msg::TrialRecord>& reader() { return r_; }

 private:
  std::unique_ptr<iterum::dds::Participant> part_;
  fdds::DomainParticipant* raw_ = nullptr;
  iterum::dds::Writer<msg::TrialRecord> w_;
  iterum::dds::Reader<msg::TrialRecord> r_;
};

// ---- reader: the supervisor's side -------------------------------------------------------

int run_reader(const std::string& qos, const std::string& transport, int domain, std::uint64_t run, int samples,
               int records, const std::string& report) {
  Endpoint ep(qos, dds_config(domain, transport), "supervisor", false);
  auto& r = ep.reader();
  msg::TrialRecord rec;
  std::ofstream out(report);
  int got = 0, bad = 0;
  auto last = Clock::now();
  const std::size_t n = static_cast<std::size_t>(samples);
  while (got < records) {
    bool any = false;
    while (r.take(rec)) {
      const double t1 = now_s();
      if (rec.run_id() != run) continue;
      any = true;
      const bool sizes_ok = rec.reference_m().size() == n && rec.reference_offset_m().size() == n &&
                            rec.rbf_offset_m().size() == n && rec.position_m().size() == n &&
                            rec.feedback_V().size() == n && rec.feedforward_V().size() == n &&
                            rec.control_V().size() == n && rec.control_V()[n - 1] == static_cast<double>(rec.trial());
      if (!sizes_ok) ++bad;
      out << rec.trial() << " " << (t1 - rec.wall_time_s()) << " " << (sizes_ok ? 1 : 0) << "\n";
      ++got;
    }
    if (any) last = Clock::now();
    if (std::chrono::duration<double>(Clock::now() - last).count() > kRecordTimeoutS + 30.0) return 3;
    if (got < records) r.wait(0.1);
  }
  out.flush();
  return bad ? 5 : 0;
}

// ---- writer: the controller's side -------------------------------------------------------

struct Outcome {
  bool ok = false;
  std::string error;
  Stats delivery_ms, write_ms, acked_ms;
  Stats filling_ms, steady_ms;  // delivery of records 3-16 / 17 on (see kHistory)
  double first_ms = NAN;
  std::size_t bad = 0;
};

Outcome run_writer(const std::string& qos, const std::string& transport, int domain, std::uint64_t run, int samples,
                   int records, std::vector<double>& write_ms, std::vector<double>& acked_ms) {
  Outcome o;
  Endpoint ep(qos, dds_config(domain, transport), "controller", true);
  auto& w = ep.writer();
  std::atomic<bool> never{false};
  if (!iterum::dds::wait_until([&] { return w.matched() > 0; }, kMatchTimeoutS, never)) {
    o.error = "no match within 20 s";
    return o;
  }
  msg::TrialRecord rec;
  rec.run_id(run);
  const auto n = static_cast<std::size_t>(samples);
  std::vector<double> ch(n);
  for (std::size_t k = 0; k < n; ++k) ch[k] = 1e-3 * std::sin(1e-3 * static_cast<double>(k));
  for (int i = 1; i <= records; ++i) {
    // A fresh record each trial, as to_message() fills it.
    rec.trial(static_cast<std::uint32_t>(i));
    rec.applied_update_trial(static_cast<std::uint32_t>(i - 1));
    rec.reference_m(ch);
    rec.reference_offset_m(ch);
    rec.rbf_offset_m(ch);
    rec.position_m(ch);
    rec.feedback_V(ch);
    rec.feedforward_V(ch);
    rec.control_V(ch);
    rec.control_V()[n - 1] = static_cast<double>(i);
    rec.parameter_count(0);
    const auto t0 = Clock::now();
    rec.wall_time_s(std::chrono::duration<double>(t0.time_since_epoch()).count());
    if (!w.write_within(rec, kRecordTimeoutS)) {
      o.error = "write blocked for 30 s at record " + std::to_string(i);
      return o;
    }
    const auto t1 = Clock::now();
    if (!w.wait_acked(kRecordTimeoutS)) {
      o.error = "record " + std::to_string(i) + " not acknowledged within 30 s";
      return o;
    }
    const auto t2 = Clock::now();
    if (i > kWarmup) {
      write_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      acked_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  o.ok = true;
  return o;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string fmt(double x, const char* f = "%.3f") {
  char b[32];
  if (std::isnan(x)) return "nan";
  std::snprintf(b, sizeof b, f, x);
  return b;
}

struct Row {
  std::string qos, transport;
  int samples;
  Outcome o;
};

// Every figure of a row, named: the RESULT line, the CSV columns and the JSON keys.
std::vector<std::pair<std::string, std::string>> fields(const Row& r) {
  const auto& o = r.o;
  return {{"qos", r.qos},
          {"transport", r.transport},
          {"samples", std::to_string(r.samples)},
          {"bytes", std::to_string(static_cast<std::size_t>(r.samples) * 56)},
          {"ok", o.ok ? "1" : "0"},
          {"records", std::to_string(o.delivery_ms.n)},
          {"delivery_median_ms", fmt(o.delivery_ms.median)},
          {"delivery_max_ms", fmt(o.delivery_ms.max)},
          {"delivery_min_ms", fmt(o.delivery_ms.min)},
          {"records_3_16_median_ms", fmt(o.filling_ms.median)},
          {"records_17_on_median_ms", fmt(o.steady_ms.median)},
          {"first_ms", fmt(o.first_ms)},
          {"write_median_ms", fmt(o.write_ms.median)},
          {"write_max_ms", fmt(o.write_ms.max)},
          {"acked_median_ms", fmt(o.acked_ms.median)},
          {"acked_max_ms", fmt(o.acked_ms.max)},
          {"error", o.error}};
}

int usage() {
  std::fprintf(stderr,
               "usage: trial_record_bench --domain D (200-209) [--records 50] [--samples 15000,60000]\n"
               "                          [--transports shm_udp,udp] [--qos project,volatile] [--out FILE.csv|.json]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int domain = -1, records = 50, samples_one = 0;
  bool reader = false;
  std::string out_path, report, sample_list = "15000,60000", transport_list = "shm_udp,udp", transport;
  std::string qos_list = "project,volatile", qos = "project";
  std::uint64_t run = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("missing value after " + a);
      return argv[++i];
    };
    try {
      if (a == "--domain") domain = std::stoi(next());
      else if (a == "--records") records = std::stoi(next());
      else if (a == "--samples") sample_list = next();
      else if (a == "--transports") transport_list = next();
      else if (a == "--qos") qos_list = next();
      else if (a == "--qos-one") qos = next();
      else if (a == "--out") out_path = next();
      else if (a == "--reader") reader = true;
      else if (a == "--transport") transport = next();
      else if (a == "--n") samples_one = std::stoi(next());
      else if (a == "--run-id") run = std::stoull(next());
      else if (a == "--report") report = next();
      else return usage();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "trial_record_bench: %s\n", e.what());
      return usage();
    }
  }
  if (domain < 200 || domain > 209 || records < 1) return usage();
  if (reader) {
    try {
      return run_reader(qos, transport, domain, run, samples_one, records + kWarmup, report);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "trial_record_bench --reader: %s\n", e.what());
      return 4;
    }
  }

  std::printf("trial_record_bench: domain %d, %d records (+%d warm-up) per case, 7 channels of N doubles, "
              "QoS writer_qos/reader_qos(kTrialData) (project) and the same VOLATILE (volatile)\n",
              domain, records, kWarmup);
  std::vector<Row> rows;
  bool all_ok = true;
  struct Case {
    std::string qos, transport;
    int samples;
  };
  std::vector<Case> cases;
  for (const auto& q : split(qos_list)) {
    for (const auto& t : split(transport_list)) {
      for (const auto& ns : split(sample_list)) cases.push_back({q, t, std::stoi(ns)});
    }
  }
  for (const Case& c : cases) {
    const std::string& q = c.qos;
    const std::string& t = c.transport;
    const int n = c.samples;
    run = (static_cast<std::uint64_t>(getpid()) << 24) ^ static_cast<std::uint64_t>(rows.size() + 1) ^
          static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
    char report_path[] = "/tmp/trial-record-report-XXXXXX";
    const int fd = mkstemp(report_path);
    if (fd >= 0) close(fd);
    const std::string run_s = std::to_string(run), domain_s = std::to_string(domain), n_s = std::to_string(n),
                      rec_s = std::to_string(records);
    const pid_t child = iterum::bench::spawn_self({"trial_record_bench", "--reader", "--qos-one", q, "--transport", t,
                                                    "--domain", domain_s, "--n", n_s, "--records", rec_s, "--run-id",
                                                    run_s, "--report", report_path});
    Row row{q, t, n, {}};
    std::vector<double> write_ms, acked_ms;
    try {
      row.o = run_writer(q, t, domain, run, n, records + kWarmup, write_ms, acked_ms);
    } catch (const std::exception& e) {
      row.o.error = e.what();
    }
    const auto reaped = iterum::bench::reap_within(child, 60.0);
    const int status = reaped.value_or(0);
    if (!reaped) {
      if (row.o.error.empty()) row.o.error = "reader did not finish";
      row.o.ok = false;
    } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      if (row.o.error.empty()) {
        row.o.error = WIFEXITED(status) && WEXITSTATUS(status) == 5 ? "reader got malformed records"
                                                                     : "reader failed (status " + std::to_string(status) + ")";
      }
      row.o.ok = false;
    }
    std::vector<double> delivery_ms, filling, steady;
    std::ifstream rf(report_path);
    unsigned trial = 0;
    double seconds = 0.0;
    int ok = 0;
    while (rf >> trial >> seconds >> ok) {
      if (!ok) ++row.o.bad;
      if (trial == 1) row.o.first_ms = 1e3 * seconds;
      if (static_cast<int>(trial) > kWarmup) {
        delivery_ms.push_back(1e3 * seconds);
        (trial <= kHistory ? filling : steady).push_back(1e3 * seconds);
      }
    }
    std::remove(report_path);
    row.o.delivery_ms = stats_of(delivery_ms);
    row.o.filling_ms = stats_of(filling);
    row.o.steady_ms = stats_of(steady);
    row.o.write_ms = stats_of(write_ms);
    row.o.acked_ms = stats_of(acked_ms);
    if (row.o.ok && row.o.delivery_ms.n != static_cast<std::size_t>(records)) {
      row.o.ok = false;
      row.o.error = "delivered " + std::to_string(row.o.delivery_ms.n) + " of " + std::to_string(records);
    }
    std::string line;
    for (const auto& [k, v] : fields(row)) line += " " + k + "=" + v;
    std::printf("RESULT%s\n", line.c_str());
    std::fflush(stdout);
    all_ok = all_ok && row.o.ok;
    rows.push_back(row);
  }
  std::printf("\n| QoS | transport | N | record | delivery median | max | records 3-16 | records 17- | first record "
              "| write() median |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const auto& r : rows) {
    const auto& d = r.o.delivery_ms;
    std::printf("| %s | %s | %d | %.2f MB | %s ms | %s ms | %s ms | %s ms | %s ms | %s ms |%s\n", r.qos.c_str(),
                r.transport.c_str(), r.samples, static_cast<double>(r.samples) * 56 / 1e6, fmt(d.median, "%.2f").c_str(),
                fmt(d.max, "%.2f").c_str(), fmt(r.o.filling_ms.median, "%.2f").c_str(),
                fmt(r.o.steady_ms.median, "%.2f").c_str(), fmt(r.o.first_ms, "%.2f").c_str(),
                fmt(r.o.write_ms.median, "%.2f").c_str(), r.o.ok ? "" : (" FAILED: " + r.o.error).c_str());
  }
  if (!out_path.empty()) {
    std::ofstream f(out_path);
    const bool json = out_path.size() >= 5 && out_path.compare(out_path.size() - 5, 5, ".json") == 0;
    if (json) f << "{\"benchmark\": \"trial_record\", \"domain\": " << domain << ", \"results\": [\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto fs = fields(rows[i]);
      if (json) {
        f << "  {";
        for (std::size_t j = 0; j < fs.size(); ++j) {
          const bool text = fs[j].first == "qos" || fs[j].first == "transport" || fs[j].first == "error";
          const std::string& v = fs[j].second;
          f << (j ? ", " : "") << "\"" << fs[j].first << "\": " << (text ? "\"" + v + "\"" : v == "nan" ? "null" : v);
        }
        f << "}" << (i + 1 < rows.size() ? ",\n" : "\n");
      } else {
        if (i == 0) {
          for (std::size_t j = 0; j < fs.size(); ++j) f << (j ? "," : "") << fs[j].first;
          f << "\n";
        }
        for (std::size_t j = 0; j < fs.size(); ++j) f << (j ? "," : "") << fs[j].second;
        f << "\n";
      }
    }
    if (json) f << "]}\n";
  }
  return all_ok ? 0 : 1;
}
