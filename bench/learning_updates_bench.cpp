// Issue 8, "learning updates per trial length": the per-trial computation of every
// learning law, for trial lengths N = 200, 2000, 15000 and 60000 samples, with the memory it
// needs. Method, how to run and the figures: BENCHMARKS.md.
//
// What is timed (one benchmark iteration = one trial's learning):
//   PType/update             PTypeIlc::update (3.8), gain 0.5, shift 1
//   RBF/adapt_trial          RbfNetwork::adapt_trial (3.6) summed over a recorded trial, L = 101
//   RBF/online_trial         N x (output_at_sample_m + adapt_at_sample): the online variant's
//                            per-sample work over one trial (it runs in the servo loop)
//   RC/update                RepetitiveControl::update (5.3), period T = N, N-bar = N/2
//   PILC_riccati/construct   LiftedModel (no dense G) + PredictiveIlc(kRiccati): once per run
//   PILC_riccati/update      PredictiveIlc::update (6.20), h = 4, gamma = 0.05, ram (6.45)
//   PILC_dense/construct     LiftedModel with dense G + PredictiveIlc(kDense); N <= 2000 only
//   PILC_dense/update        the same law's update (an N x N matrix-vector product)
//   Gradient/update          GradientIlc::update, beta = 1.5 (ch6_gradient_ilc_none), ram (6.45)
//   NormOptimal/construct    NormOptimalIlc (lifted model, Riccati gains): once per run
//   NormOptimal/update       NormOptimalIlc::update, q = 1, r = 0.01 (ch6_norm_optimal_ilc_none)
//   ModelFree/update         ModelFreeIlc::update: a_{k+1} from the two probes' outputs (the
//                            iteration's third trial; the two probe signals are cheaper still)
//   Filtered/update          FilteredIlc::update, L = 0.5 e(t + 1), order-2 zero-phase Q at 200 Hz
//   CrossCoupled/update      two axes of N samples each: both axes' filtered ILC as above, then
//                            CrossCoupling on e1 - e2 (the gantry's law; the trial is still N samples long)
//
// Memory. Before the benchmarks run, every law's objects are built once on their own and
// the growth of the process' resident set is read from /proc/self/status:
//   setup_peak_bytes = VmHWM after the build - VmRSS before it, with the high-water mark
//                      reset to the current RSS just before the build (echo 5 >
//                      /proc/self/clear_refs): the peak while constructing (for dense
//                      predictive ILC this includes G, a G'G + gamma I and its factor);
//   resident_bytes   = VmRSS with the objects alive, after one update - VmRSS before: what
//                      the law keeps between trials;
//   update_peak_bytes = VmHWM during a second update - VmRSS just before it, the mark reset
//                      just before that update: the temporary memory one update needs on
//                      top of what the law keeps (its working vectors and matrices).
// "Objects" are the law and the trial vectors it reads and writes (input, error, next).
// glibc's mmap threshold is fixed at 64 KiB (mallopt), so every large block is fresh
// mmapped memory that is counted when touched and returned when freed; blocks below
// 64 KiB may reuse freed heap and be under-counted by that much at most.
// The figures are attached to each benchmark as counters (constant over repetitions).
//
// Startup check: Riccati == dense to 1e-9 relative at N = 2000 (the unit tests check
// N = 200), on a random error and on the unit step's error; exit 1 if it fails.
//
// After the run a Markdown table of medians (over --benchmark_repetitions) is printed with
// the ratios of BENCHMARKS.md, all from this run. Defaults when not given on the command
// line: --benchmark_repetitions=5 --benchmark_min_time=0.2.
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bench/learning_update_objects.hpp"

namespace {

using namespace iterum;
using namespace iterum::bench_objects;
using Eigen::VectorXd;

const std::vector<int> kLengths = {200, 2000, 15000, 60000};
const std::vector<int> kDenseLengths = {200, 2000};  // dense N x N at 15000 would be 1.8 GB

// ---- memory ---------------------------------------------------------------------------

long status_kib(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  const std::string k = std::string(key) + ":";
  while (std::getline(f, line)) {
    if (line.compare(0, k.size(), k) == 0) return std::stol(line.substr(k.size()));
  }
  return -1;
}

bool reset_peak_rss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
  f.flush();
  return static_cast<bool>(f);
}

struct Memory {
  double setup_peak_bytes = 0.0;
  double resident_bytes = 0.0;
  double update_peak_bytes = 0.0;
};
std::map<std::string, Memory> g_memory;  // key: "<family>/<N>"
bool g_peak_reset_works = true;

// Builds the objects with make(), runs one update with them, and records the RSS growth.
template <class Make>
auto measure(const std::string& key, Make make) {
  const long before = status_kib("VmRSS");
  g_peak_reset_works = reset_peak_rss() && g_peak_reset_works;
  auto objects = make();
  objects->run();
  const long peak = status_kib("VmHWM"), after = status_kib("VmRSS");
  Memory m;
  m.setup_peak_bytes = 1024.0 * static_cast<double>(std::max(peak, after) - before);
  m.resident_bytes = 1024.0 * static_cast<double>(after - before);
  // The update on its own: a second one, from the steady state the first one left.
  const long before_update = status_kib("VmRSS");
  g_peak_reset_works = reset_peak_rss() && g_peak_reset_works;
  objects->run();
  const long update_peak = status_kib("VmHWM");
  m.update_peak_bytes = 1024.0 * static_cast<double>(std::max(update_peak, before_update) - before_update);
  g_memory[key] = m;
  return objects;
}

void set_memory_counters(benchmark::State& state, const std::string& key) {
  const auto it = g_memory.find(key);
  if (it == g_memory.end()) return;
  state.counters["setup_peak_bytes"] =
      benchmark::Counter(it->second.setup_peak_bytes, benchmark::Counter::kDefaults, benchmark::Counter::kIs1024);
  state.counters["resident_bytes"] =
      benchmark::Counter(it->second.resident_bytes, benchmark::Counter::kDefaults, benchmark::Counter::kIs1024);
  state.counters["update_peak_bytes"] =
      benchmark::Counter(it->second.update_peak_bytes, benchmark::Counter::kDefaults, benchmark::Counter::kIs1024);
}

// Built once (in the memory pass) and reused by the update benchmarks and the check.
std::map<std::pair<int, int>, std::unique_ptr<PilcObjects>> g_pilc;  // (solver, N)

PilcObjects& pilc(int n, learning::PredictiveIlcSolver solver) {
  auto& slot = g_pilc[{static_cast<int>(solver), n}];
  if (!slot) slot = std::make_unique<PilcObjects>(n, solver);
  return *slot;
}

const char* solver_name(learning::PredictiveIlcSolver s) {
  return s == learning::PredictiveIlcSolver::kDense ? "PILC_dense" : "PILC_riccati";
}

std::string key(const std::string& family, int n) { return family + "/" + std::to_string(n); }

// ---- benchmarks ----------------------------------------------------------------------------

void bm_ptype(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  PTypeObjects o(n);
  for (auto _ : state) {
    o.run();
    benchmark::ClobberMemory();
  }
  set_memory_counters(state, key("PType", n));
}

void bm_rbf_trial(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  RbfObjects o(n);
  for (auto _ : state) {
    o.run();
    benchmark::ClobberMemory();
  }
  set_memory_counters(state, key("RBF", n));
}

void bm_rbf_online(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  RbfObjects o(n);
  for (auto _ : state) benchmark::DoNotOptimize(o.run_online());
  set_memory_counters(state, key("RBF", n));
}

void bm_rc(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  RcObjects o(n);
  for (auto _ : state) {
    o.run();
    benchmark::ClobberMemory();
  }
  set_memory_counters(state, key("RC", n));
}

void bm_model_free(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  ModelFreeObjects o(n);
  for (auto _ : state) {
    o.run();
    benchmark::ClobberMemory();
  }
  set_memory_counters(state, key("ModelFree", n));
}

void bm_filtered(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  FilteredObjects o(n);
  for (auto _ : state) {
    o.run();
    benchmark::ClobberMemory();
  }
  set_memory_counters(state, key("Filtered", n));
}

void bm_cross_coupled(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  CrossCoupledObjects o(n);
  for (auto _ : state) {
    o.run();
    benchmark::ClobberMemory();
  }
  set_memory_counters(state, key("CrossCoupled", n));
}

void bm_pilc_construct(benchmark::State& state, learning::PredictiveIlcSolver solver) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    learning::PredictiveIlc law = build_law(n, solver);
    benchmark::DoNotOptimize(law);
  }
  set_memory_counters(state, key(solver_name(solver), n));
}

void bm_pilc_update(benchmark::State& state, learning::PredictiveIlcSolver solver) {
  const int n = static_cast<int>(state.range(0));
  PilcObjects& o = pilc(n, solver);
  for (auto _ : state) {
    o.run();
    benchmark::ClobberMemory();
  }
  set_memory_counters(state, key(solver_name(solver), n));
}

void bm_gradient(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  GradientObjects o(n);
  for (auto _ : state) {
    o.run();
    benchmark::ClobberMemory();
  }
  set_memory_counters(state, key("Gradient", n));
}

void bm_norm_optimal_construct(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    learning::NormOptimalIlc ilc = build_norm_optimal(n);
    benchmark::DoNotOptimize(ilc);
  }
  set_memory_counters(state, key("NormOptimal", n));
}

void bm_norm_optimal_update(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  NormOptimalObjects o(n);
  for (auto _ : state) {
    o.run();
    benchmark::ClobberMemory();
  }
  set_memory_counters(state, key("NormOptimal", n));
}

// ---- memory pass and check ---------------------------------------------------------------

void memory_pass() {
  mallopt(M_MMAP_THRESHOLD, 64 * 1024);  // fixed threshold: large blocks always mmapped
  // Warm-up, discarded: the first build of each kind touches code and static data pages
  // (counted in VmRSS too) that are not the law's memory.
  for (int i = 0; i < 2; ++i) {
    measure("warm-up", [] { return std::make_unique<PTypeObjects>(200); });
    measure("warm-up", [] { return std::make_unique<RbfObjects>(200); });
    measure("warm-up", [] { return std::make_unique<RcObjects>(200); });
    measure("warm-up", [] { return std::make_unique<ModelFreeObjects>(200); });
    measure("warm-up", [] { return std::make_unique<FilteredObjects>(200); });
    measure("warm-up", [] { return std::make_unique<CrossCoupledObjects>(200); });
    measure("warm-up", [] { return std::make_unique<PilcObjects>(200, learning::PredictiveIlcSolver::kRiccati); });
    measure("warm-up", [] { return std::make_unique<PilcObjects>(200, learning::PredictiveIlcSolver::kDense); });
    measure("warm-up", [] { return std::make_unique<GradientObjects>(200); });
    measure("warm-up", [] { return std::make_unique<NormOptimalObjects>(200); });
  }
  g_memory.erase("warm-up");
  for (int n : kLengths) {
    measure(key("PType", n), [n] { return std::make_unique<PTypeObjects>(n); });
    measure(key("RBF", n), [n] { return std::make_unique<RbfObjects>(n); });
    measure(key("RC", n), [n] { return std::make_unique<RcObjects>(n); });
    measure(key("ModelFree", n), [n] { return std::make_unique<ModelFreeObjects>(n); });
    measure(key("Filtered", n), [n] { return std::make_unique<FilteredObjects>(n); });
    measure(key("CrossCoupled", n), [n] { return std::make_unique<CrossCoupledObjects>(n); });
    g_pilc[{static_cast<int>(learning::PredictiveIlcSolver::kRiccati), n}] = measure(
        key("PILC_riccati", n), [n] { return std::make_unique<PilcObjects>(n, learning::PredictiveIlcSolver::kRiccati); });
    measure(key("Gradient", n), [n] { return std::make_unique<GradientObjects>(n); });
    measure(key("NormOptimal", n), [n] { return std::make_unique<NormOptimalObjects>(n); });
  }
  for (int n : kDenseLengths) {
    g_pilc[{static_cast<int>(learning::PredictiveIlcSolver::kDense), n}] = measure(
        key("PILC_dense", n), [n] { return std::make_unique<PilcObjects>(n, learning::PredictiveIlcSolver::kDense); });
  }
}

// Riccati == dense to 1e-9 relative at N = 2000 (tests/predictive_ilc_test.cpp: N = 200).
bool check_riccati_equals_dense(int n) {
  const PilcObjects& dense = pilc(n, learning::PredictiveIlcSolver::kDense);
  const PilcObjects& riccati = pilc(n, learning::PredictiveIlcSolver::kRiccati);
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  VectorXd random(dense.law.error_size());
  for (Eigen::Index k = 0; k < random.size(); ++k) random[k] = d(g);
  const VectorXd step = VectorXd::Ones(dense.law.error_size());  // first trial of section 6.4: e = 1 - 0
  bool ok = true;
  for (const auto& [what, e] : {std::pair<const char*, const VectorXd&>{"random error", random},
                                std::pair<const char*, const VectorXd&>{"unit-step error", step}}) {
    VectorXd du_dense(dense.law.input_size()), du_riccati(dense.law.input_size());
    const bool ran = dense.law.increment(e, du_dense) == learning::UpdateStatus::kOk &&
                     riccati.law.increment(e, du_riccati) == learning::UpdateStatus::kOk;
    const double rel = ran ? (du_riccati - du_dense).norm() / du_dense.norm() : INFINITY;
    const bool pass = rel < 1e-9;
    std::printf("check: Riccati == dense at N = %d, %s: relative difference %.2e (limit 1e-9) %s\n", n, what, rel,
                pass ? "ok" : "FAILED");
    ok = ok && pass;
  }
  return ok;
}

// ---- results table -----------------------------------------------------------------------

double median_of(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

struct Result {
  std::vector<double> real_s, cpu_s;  // per repetition, seconds per iteration
  double median_real_aggregate_s = -1.0, median_cpu_aggregate_s = -1.0;
  double median() const { return median_real_aggregate_s >= 0.0 ? median_real_aggregate_s : median_of(real_s); }
  double median_cpu() const { return median_cpu_aggregate_s >= 0.0 ? median_cpu_aggregate_s : median_of(cpu_s); }
};

class TableReporter : public benchmark::ConsoleReporter {
 public:
  explicit TableReporter(OutputOptions options) : benchmark::ConsoleReporter(options) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    benchmark::ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      Result& res = results_[r.run_name.function_name + "/" + r.run_name.args];
      const double unit = benchmark::GetTimeUnitMultiplier(r.time_unit);
      const double real = r.GetAdjustedRealTime() / unit, cpu = r.GetAdjustedCPUTime() / unit;
      if (r.run_type == Run::RT_Iteration) {
        res.real_s.push_back(real);
        res.cpu_s.push_back(cpu);
      } else if (r.aggregate_name == "median") {
        res.median_real_aggregate_s = real;
        res.median_cpu_aggregate_s = cpu;
      }
    }
  }
  const Result* find(const std::string& name) const {
    const auto it = results_.find(name);
    return it == results_.end() ? nullptr : &it->second;
  }
  std::size_t repetitions() const {
    std::size_t r = 0;
    for (const auto& kv : results_) r = std::max(r, kv.second.real_s.size());
    return r;
  }

 private:
  std::map<std::string, Result> results_;
};

std::string time_text(double s) {
  char b[32];
  if (std::isnan(s)) return "-";
  if (s < 1e-3) {
    std::snprintf(b, sizeof b, "%.1f µs", s * 1e6);
  } else if (s < 1.0) {
    std::snprintf(b, sizeof b, "%.2f ms", s * 1e3);
  } else {
    std::snprintf(b, sizeof b, "%.2f s", s);
  }
  return b;
}

// Below 64 KiB the method cannot tell (heap reuse under the mmap threshold, 4 KiB pages).
constexpr double kMemoryResolutionBytes = 64.0 * 1024.0;

std::string bytes_text(double v) {
  char b[32];
  if (v < kMemoryResolutionBytes) return "< 64 KiB";
  if (v < 1024.0 * 1024.0) {
    std::snprintf(b, sizeof b, "%.0f KiB", v / 1024.0);
  } else {
    std::snprintf(b, sizeof b, "%.1f MiB", v / (1024.0 * 1024.0));
  }
  return b;
}

std::string percent_text(double f) {
  char b[32];
  if (std::isnan(f)) return "-";
  if (f < 1e-4) {
    std::snprintf(b, sizeof b, "%.1e %%", f * 100.0);
  } else {
    std::snprintf(b, sizeof b, "%.4f %%", f * 100.0);
  }
  return b;
}

void print_table(const TableReporter& rep) {
  struct Row {
    const char* name;      // benchmark family
    const char* memory;    // memory key family
    const char* label;
    bool per_trial;        // a per-trial update (the 1 % target applies)
  };
  const Row rows[] = {
      {"PType/update", "PType", "P-type ILC update (3.8)", true},
      {"RBF/adapt_trial", "RBF", "RBF L=101 adapt_trial (batch)", true},
      {"RBF/online_trial", "RBF", "RBF L=101 online, N samples", true},
      {"RC/update", "RC", "repetitive control update (5.3)", true},
      {"ModelFree/update", "ModelFree", "model-free gradient ILC update", true},
      {"Filtered/update", "Filtered", "filtered ILC update, Q order 2", true},
      {"CrossCoupled/update", "CrossCoupled", "cross-coupled ILC, 2 axes x N", true},
      {"PILC_riccati/update", "PILC_riccati", "predictive ILC update, Riccati", true},
      {"PILC_riccati/construct", "PILC_riccati", "predictive ILC construct, Riccati", false},
      {"PILC_dense/update", "PILC_dense", "predictive ILC update, dense", true},
      {"PILC_dense/construct", "PILC_dense", "predictive ILC construct, dense", false},
      {"Gradient/update", "Gradient", "gradient ILC update", true},
      {"NormOptimal/update", "NormOptimal", "norm-optimal ILC update", true},
      {"NormOptimal/construct", "NormOptimal", "norm-optimal ILC construct", false},
  };
  const double target_bytes = 100e6;
  std::printf("\n## Medians of %zu repetitions; trial duration = N x 0.4 ms (2.5 kHz)\n\n", rep.repetitions());
  std::printf("| law | N | wall | CPU | trial | wall / trial | setup peak RSS | resident RSS | update peak RSS | N = 15000 target |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  std::vector<std::string> missed;  // N = 15000 rows over 60 ms or 100 MB
  for (const Row& row : rows) {
    for (int n : kLengths) {
      const Result* r = rep.find(std::string(row.name) + "/" + std::to_string(n));
      if (!r) continue;
      const double t = r->median(), trial = n * kSamplePeriodS, f = t / trial;
      const auto mem = g_memory.find(key(row.memory, n));
      const Memory m = mem == g_memory.end() ? Memory{} : mem->second;
      std::string verdict = "";
      if (n == 15000 && row.per_trial) {
        const bool ok = f < 0.01 && m.setup_peak_bytes < target_bytes && m.update_peak_bytes < target_bytes;
        verdict = ok ? "met" : "NOT met";
        if (!ok) missed.push_back(std::string(row.label) + " (" + time_text(t) + ", " + bytes_text(m.setup_peak_bytes) + ")");
      } else if (!row.per_trial) {
        verdict = "(once per run)";
      }
      std::printf("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s |\n", row.label, n, time_text(t).c_str(),
                  time_text(r->median_cpu()).c_str(), time_text(trial).c_str(), percent_text(f).c_str(),
                  bytes_text(m.setup_peak_bytes).c_str(), bytes_text(m.resident_bytes).c_str(),
                  bytes_text(m.update_peak_bytes).c_str(), verdict.c_str());
    }
  }
  if (rep.find("PILC_dense/update/200") || rep.find("PILC_dense/update/2000")) {
    std::printf("| predictive ILC update, dense | 15000 | not run | | 6.00 s | | G alone: 1.8 GB | | | NOT met |\n");
    missed.push_back("predictive ILC update, dense (not run: G alone is 1.8 GB, 4 N^2 doubles = 7.2 GB while constructing)");
  }
  // The online RBF runs in the servo loop: its per-sample cost against the 0.4 ms sample.
  std::string online;
  for (int n : kLengths) {
    const Result* r = rep.find("RBF/online_trial/" + std::to_string(n));
    if (!r) continue;
    char b[96];
    std::snprintf(b, sizeof b, "%sN = %d: %.1f ns (%s of 0.4 ms)", online.empty() ? "" : "; ", n, 1e9 * r->median() / n,
                  percent_text(r->median() / n / kSamplePeriodS).c_str());
    online += b;
  }
  std::printf("\n");
  if (missed.empty()) {
    std::printf("N = 15000 target (update <= 60 ms, peak < 100 MB): met by every law measured\n");
  } else {
    std::string text;
    for (const auto& m : missed) text += (text.empty() ? "" : "; ") + m;
    std::printf("N = 15000 target (update <= 60 ms, peak < 100 MB): NOT met by %s\n", text.c_str());
  }
  if (!online.empty()) std::printf("RBF online, per sample (wall): %s\n", online.c_str());
  for (int n : kDenseLengths) {
    const std::string sn = std::to_string(n);
    const Result* ru = rep.find("PILC_riccati/update/" + sn);
    const Result* du = rep.find("PILC_dense/update/" + sn);
    const Result* rc = rep.find("PILC_riccati/construct/" + sn);
    const Result* dc = rep.find("PILC_dense/construct/" + sn);
    const auto rm = g_memory.find(key("PILC_riccati", n)), dm = g_memory.find(key("PILC_dense", n));
    std::string parts;
    char b[96];
    auto add = [&parts](const char* text) { parts += (parts.empty() ? " " : ", ") + std::string(text); };
    if (ru && du) {
      std::snprintf(b, sizeof b, "update %.3g", ru->median() / du->median());
      add(b);
    }
    if (rc && dc) {
      std::snprintf(b, sizeof b, "construct %.3g", rc->median() / dc->median());
      add(b);
    }
    if (rm != g_memory.end() && dm != g_memory.end() && rm->second.resident_bytes >= kMemoryResolutionBytes &&
        dm->second.resident_bytes >= kMemoryResolutionBytes) {
      std::snprintf(b, sizeof b, "setup peak RSS %.3g, resident RSS %.3g",
                    rm->second.setup_peak_bytes / dm->second.setup_peak_bytes,
                    rm->second.resident_bytes / dm->second.resident_bytes);
      add(b);
    }
    if (!parts.empty()) std::printf("Riccati / dense at N = %d (wall medians, this run):%s\n", n, parts.c_str());
  }
  if (!g_peak_reset_works) std::printf("note: /proc/self/clear_refs not writable: setup peak is VmHWM since start\n");
}

bool has_flag(int argc, char** argv, const std::string& flag) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]).rfind(flag, 0) == 0) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  std::string reps = "--benchmark_repetitions=5", min_time = "--benchmark_min_time=0.2";
  if (!has_flag(argc, argv, "--benchmark_repetitions")) args.push_back(&reps[0]);
  if (!has_flag(argc, argv, "--benchmark_min_time")) args.push_back(&min_time[0]);
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 2;

  memory_pass();
  if (!check_riccati_equals_dense(2000)) return 1;

  using S = learning::PredictiveIlcSolver;
  auto lengths = [](benchmark::internal::Benchmark* b, const std::vector<int>& ns) {
    for (int n : ns) b->Arg(n);
  };
  lengths(benchmark::RegisterBenchmark("PType/update", bm_ptype)->Unit(benchmark::kMicrosecond), kLengths);
  lengths(benchmark::RegisterBenchmark("RBF/adapt_trial", bm_rbf_trial)->Unit(benchmark::kMicrosecond), kLengths);
  lengths(benchmark::RegisterBenchmark("RBF/online_trial", bm_rbf_online)->Unit(benchmark::kMicrosecond), kLengths);
  lengths(benchmark::RegisterBenchmark("RC/update", bm_rc)->Unit(benchmark::kMicrosecond), kLengths);
  lengths(benchmark::RegisterBenchmark("ModelFree/update", bm_model_free)->Unit(benchmark::kMicrosecond), kLengths);
  lengths(benchmark::RegisterBenchmark("Filtered/update", bm_filtered)->Unit(benchmark::kMicrosecond), kLengths);
  lengths(benchmark::RegisterBenchmark("CrossCoupled/update", bm_cross_coupled)->Unit(benchmark::kMicrosecond), kLengths);
  lengths(benchmark::RegisterBenchmark("PILC_riccati/update", bm_pilc_update, S::kRiccati)->Unit(benchmark::kMicrosecond),
          kLengths);
  lengths(benchmark::RegisterBenchmark("PILC_riccati/construct", bm_pilc_construct, S::kRiccati)
              ->Unit(benchmark::kMillisecond),
          kLengths);
  lengths(benchmark::RegisterBenchmark("PILC_dense/update", bm_pilc_update, S::kDense)->Unit(benchmark::kMicrosecond),
          kDenseLengths);
  lengths(
      benchmark::RegisterBenchmark("PILC_dense/construct", bm_pilc_construct, S::kDense)->Unit(benchmark::kMillisecond),
      kDenseLengths);
  lengths(benchmark::RegisterBenchmark("Gradient/update", bm_gradient)->Unit(benchmark::kMicrosecond), kLengths);
  lengths(benchmark::RegisterBenchmark("NormOptimal/update", bm_norm_optimal_update)->Unit(benchmark::kMicrosecond),
          kLengths);
  lengths(benchmark::RegisterBenchmark("NormOptimal/construct", bm_norm_optimal_construct)->Unit(benchmark::kMillisecond),
          kLengths);

  // The library picks colour for its own reporter only; do the same for ours.
  TableReporter reporter(isatty(fileno(stdout)) ? benchmark::ConsoleReporter::OO_ColorTabular
                                                : benchmark::ConsoleReporter::OO_Tabular);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_table(reporter);
  benchmark::Shutdown();
  return 0;
}
