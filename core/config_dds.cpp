// The deployment sections, dds: and realtime:, left out of the config digest so that each
// host may name its own interfaces, peers and scheduling (DEPLOY.md).
#include <sched.h>

#include "core/config_sections.hpp"

namespace iterum::config::sections {
using namespace schema;

namespace {

bool is_ipv4(const std::string& a) {
  int parts = 0;
  std::size_t i = 0;
  while (i <= a.size()) {
    std::size_t j = a.find('.', i);
    if (j == std::string::npos) j = a.size();
    const std::string p = a.substr(i, j - i);
    if (p.empty() || p.size() > 3 || p.find_first_not_of("0123456789") != std::string::npos || std::stoi(p) > 255) {
      return false;
    }
    ++parts;
    i = j + 1;
  }
  return parts == 4;
}

const SectionSpec& server_spec() {
  static const DdsConfig d{};
  static const SectionSpec spec{
      "the Fast DDS Discovery Server this host is a client of",
      {
          text("address", std::nullopt, "where the discovery server listens").typed("IPv4 address"),
          whole("port", d.server_port, "", "its UDP port", between(1, 65535)),
          whole("id", d.server_id, "", "the server's id (fastdds discovery -i)", between(0, 255)),
      }};
  return spec;
}

const SectionSpec& security_spec() {
  static const SectionSpec spec{
      "DDS Security with Fast DDS' builtin plugins (SECURITY.md)",
      {
          flag("enabled", true, "authenticate, encrypt and check permissions"),
          text("pki_dir", std::nullopt,
               "<pki_dir>/<role>/{cert.pem,key.pem,permissions.p7s} and <pki_dir>/{ca.pem,governance.p7s}, relative "
               "to the config's folder (scripts/make-demo-pki DIR creates one)")
              .typed("directory"),
      }};
  return spec;
}

std::vector<std::string> addresses(Section& s, const std::string& key) {
  auto list = s.text_list(key);
  for (const auto& a : list) {
    if (!is_ipv4(a)) s.fail(key, "'" + a + "' is not an IPv4 address");
  }
  return list;
}

void read_server(Section& s, DdsConfig& dds) {
  Section d = s.child("server");
  dds.server_address = d.text("address");
  if (!is_ipv4(dds.server_address)) d.fail("address", "'" + dds.server_address + "' is not an IPv4 address");
  dds.server_port = d.whole("port");
  dds.server_id = d.whole("id");
  d.done();
}

}  // namespace

const SectionSpec& dds_spec() {
  static const DdsConfig d{};
  static const SectionSpec spec{
      "how the nodes meet and talk (deployment: not in the digest)",
      {
          whole("domain_id", d.domain_id, "", "DDS domain", between(0, 232)),
          choice("transport", {"shm_udp", "udp"}, "shm_udp", "shared memory and UDP, or UDP only"),
          number("stall_timeout_s", d.stall_timeout_s, "s", "longest wait for the next servo sample",
                 rule("> 0", [](double v) { return v > 0.0; }, "must be positive")),
          number("trial_timeout_s", d.trial_timeout_s, "s", "longest wait for a trial record or learning update",
                 rule("> 0", [](double v) { return v > 0.0; }, "must be positive")),
          number("controller_resume_s", d.controller_resume_s, "s",
                 "> 0: the plant holds its safe state that long for a restarted controller to resume the run; 0: the "
                 "run ends",
                 non_negative()),
          text("profiles_file", d.profiles_file, "optional Fast DDS XML profiles"),
          whole("participant_id", d.participant_id, "", "RTPS participant id (ports); -1: the first free one",
                rule("-1 or 0 to 119", [](double v) { return v >= -1 && v <= 119; },
                     "must be -1 (automatic) or 0-119")),
          choice("plant_nodes", {"one", "per_axis"}, "one",
                 "several axes: one plant node for all, or one per axis (one per drive), each publishing its own "
                 "axis' measurement"),
          texts("interfaces", "addresses UDP may use").if_absent("[127.0.0.1]").typed("list of IPv4 addresses"),
          choice("discovery", {"multicast", "unicast", "server"}, "multicast",
                 "SPDP multicast; unicast: initial peers only; server: a Discovery Server's client"),
          texts("peers", "the other hosts' addresses")
              .typed("list of IPv4 addresses")
              .only_when("dds.discovery: unicast"),
          section("server", server_spec(), "the discovery server")
              .if_absent("required with discovery: server")
              .only_when("dds.discovery: server"),
          section("security", security_spec(), "DDS Security").if_absent("off"),
          choice("foreign_writers", {"warn", "fail", "ignore"}, std::nullopt,
                 "a sample on a topic a node reads whose writer is not the expected peer (SECURITY.md): dropped and "
                 "a warning; dropped and the run fails; or used, unchecked")
              .if_absent("warn; fail with security enabled"),
          whole("dropped_samples_warn", d.dropped_samples_warn, "",
                "a node that dropped more samples than this (invalid, stale, foreign, late) is a warning",
                at_least(0)),
      }};
  return spec;
}

void read_dds(Section& top, ExperimentConfig& c) {
  if (!top.has_child("dds")) return;
  Section s = top.child("dds");
  auto& dds = c.dds;
  dds.domain_id = s.whole("domain_id");
  dds.transport = s.choice("transport") == "udp" ? Transport::kUdp : Transport::kSharedMemoryAndUdp;
  dds.stall_timeout_s = s.number("stall_timeout_s");
  dds.trial_timeout_s = s.number("trial_timeout_s");
  dds.controller_resume_s = s.number("controller_resume_s");
  dds.profiles_file = s.text("profiles_file");
  dds.participant_id = s.whole("participant_id");
  dds.plant_nodes = s.choice("plant_nodes") == "per_axis" ? PlantNodes::kPerAxis : PlantNodes::kOne;
  if (s.has("interfaces")) {
    dds.interfaces = addresses(s, "interfaces");
  } else {
    s.mark_used("interfaces");
  }
  const std::string disc = s.choice("discovery");
  dds.discovery = disc == "unicast" ? Discovery::kUnicast : disc == "server" ? Discovery::kServer : Discovery::kMulticast;
  if (dds.discovery == Discovery::kUnicast) {
    dds.peers = addresses(s, "peers");
  } else {
    s.mark_used("peers");
  }
  if (dds.discovery == Discovery::kServer) {
    read_server(s, dds);
  } else {
    s.mark_used("server");
  }
  if (s.has_child("security")) {
    Section d = s.child("security");
    dds.security.enabled = d.boolean("enabled");
    dds.security.pki_dir = d.text("pki_dir");  // resolve_files checks and resolves it
    d.done();
  } else {
    s.mark_used("security");
  }
  if (s.has("foreign_writers")) {
    const std::string p = s.choice("foreign_writers");
    dds.foreign_writers = p == "fail" ? ForeignWriterPolicy::kFail
                          : p == "ignore" ? ForeignWriterPolicy::kIgnore
                                          : ForeignWriterPolicy::kWarn;
  } else {
    s.mark_used("foreign_writers");
    dds.foreign_writers = dds.security.enabled ? ForeignWriterPolicy::kFail : ForeignWriterPolicy::kWarn;
  }
  dds.dropped_samples_warn = s.whole("dropped_samples_warn");
  s.done();
}

const SectionSpec& realtime_spec() {
  static const RealtimeConfig d{};
  static const std::string cpus = std::to_string(CPU_SETSIZE - 1);
  static const SectionSpec spec{
      "how this host runs the servo nodes in timing: realtime (deployment: not in the digest)",
      {
          whole("fifo_priority", d.fifo_priority, "", "SCHED_FIFO priority of the servo path", between(1, 98)),
          flag("keep_cpus_awake", d.keep_cpus_awake,
               "keep every CPU out of its idle state while the loop runs (/dev/cpu_dma_latency = 0, a poller per CPU)"),
          whole("servo_cpu", d.servo_cpu, "", "the one CPU the servo path runs on; -1: any",
                rule("-1 or 0 to " + cpus, [](double v) { return v >= -1 && v < CPU_SETSIZE; },
                     "must be -1 (any CPU) or a CPU number, 0 to " + cpus)),
          whole("servo_receive_port", d.servo_receive_port, "",
                "P: the servo readers' own receive thread on UDP port P (plant) and P+1 (controller) of the first "
                "dds.interfaces address; -1: off",
                rule("-1 or 1024 to 65534", [](double v) { return v == -1 || (v >= 1024 && v <= 65534); },
                     "must be -1 (off) or a UDP port from 1024 to 65534 (the controller takes the next)")),
      }};
  return spec;
}

void read_realtime(Section& top, ExperimentConfig& c) {
  if (!top.has_child("realtime")) return;
  Section s = top.child("realtime");
  auto& rt = c.realtime;
  rt.fifo_priority = s.whole("fifo_priority");
  rt.keep_cpus_awake = s.boolean("keep_cpus_awake");
  rt.servo_cpu = s.whole("servo_cpu");
  rt.servo_receive_port = s.whole("servo_receive_port");
  if (rt.servo_receive_port != -1 && c.dds.interfaces.empty()) {
    s.fail("servo_receive_port", "needs dds.interfaces: the servo readers listen on its first address");
  }
  s.done();
}

}  // namespace iterum::config::sections
