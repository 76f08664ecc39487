// Experiment configuration: one YAML file describes a whole experiment. Loading
// validates everything up front; any problem is a ConfigError naming file, line and key.
// The structs are here; each section's schema and reader is in core/config_<section>.cpp,
// and what the config names on the file system is resolved after parsing
// (core/config_files.cpp).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "learning/adaptive_ripple_feedforward.hpp"
#include "learning/inverse_model_feedforward.hpp"
#include "learning/pid_controller.hpp"
#include "plant/gantry_plant.hpp"
#include "plant/lpm_plant.hpp"
#include "plant/lti_plant.hpp"
#include "plant/measurement_noise.hpp"
#include "plant/pmlm_plant.hpp"
#include "plant/two_inertia_plant.hpp"

namespace iterum::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class TimingMode { kLockstep, kRealtime };

enum class PlantType { kPmlm, kLti, kLpm, kTwoInertia };

// An LTI plant of chapters 5-6: transfer function or state space, optional input delay.
struct LtiConfig {
  plant::StateSpace model;         // continuous time
  double input_delay_s = 0.0;
  std::vector<double> initial_state;  // x0 (empty: zero)
};

// A sinusoidal disturbance A sin(w t), t the time since the plant was last reset (the
// trial, for ILC; the run, for RC): e.g. section 6.4's repetitive sin(0.0314 t).
struct Disturbance {
  double amplitude = 0.0;
  double frequency_rad_s = 0.0;
};

// Physical limits the plant enforces, counted per trial (safety): input saturation, the
// drive's force limit, and end stops that halt the axis.
struct PlantLimits {
  double input_max = 1e300;  // |u|: volts for the motors (LD3810: 320 V continuous)
  double force_N = 1e300;    // drive force (PMLM peak 1300 N; LPM Table 4.1: 40 N)
  bool end_stops = false;
  double end_stop_low_m = 0.0, end_stop_high_m = 0.0;  // positions where the axis hits its stops
};

struct PlantConfig {
  PlantType type = PlantType::kPmlm;
  plant::PmlmParameters pmlm;
  LtiConfig lti;
  plant::LpmParameters lpm;  // (4.14); its own noise is unused: measurement_noise below
  plant::TwoInertiaParameters two_inertia;  // the flexible drive (plant/two_inertia_plant.hpp)
  double travel_m = 0.0;  // usable length of travel
  int substeps = 1;       // RK4 steps per sample period
  plant::PmlmState initial_state;
  bool reset_between_trials = true;
  plant::MeasurementNoiseParameters noise;
  Disturbance output_disturbance;  // added to the measured output
  Disturbance input_disturbance;   // added to the input the plant receives
  // Initial-state error: at every reset, Gaussian noise of this spread on the position
  // (motors) or on every state (LTI), seeded.
  plant::MeasurementNoiseParameters initial_state_error;
  PlantLimits limits;
  // plant.type: external: no simulator; a drive node on the domain is the plant
  // (docs/PLANT-PROTOCOL.md). type is then kLti with the declared model in lti, if any.
  bool external = false;
  bool has_model = true;        // false: external without plant.model
  double join_timeout_s = 60.0;  // how long iterum run waits for the drive node
};

enum class FeedforwardType {
  kNone,
  kInverseModel,    // fixed inverse of (2.10): section 3.4's standard controller
  kAdaptiveRipple,  // (2.18) from online RLS estimates (2.21)-(2.28): chapter 2
};

struct ControllerConfig {
  bool feedback = true;      // false: no feedback law (RC and predictive ILC act on the open loop)
  learning::PidGains gains;  // PD when ki = 0
  FeedforwardType feedforward = FeedforwardType::kNone;
  learning::LinearMotorModel feedforward_model;         // kInverseModel
  learning::AdaptiveRippleFeedforwardConfig adaptive;   // kAdaptiveRipple
  // kAdaptiveRipple: the identification.json (as written in the config) whose dominant
  // frequency resolve_files puts in adaptive; empty: ripple_frequency_per_mm was given.
  std::string ripple_frequency_from;
  int publish_estimates_every = 25;                     // samples between ParameterEstimates
};

enum class TrajectoryType { kMinimumJerk, kConstantVelocity, kSinusoid, kStep, kFile };

struct TrajectoryConfig {
  TrajectoryType type = TrajectoryType::kMinimumJerk;
  double start_m = 0.0;
  // minimum_jerk (2.29)
  double distance_m = 0.0;
  double move_time_s = 0.0;
  bool return_to_start = true;
  // constant_velocity (section 2.3)
  double velocity_m_s = 0.0;
  double duration_s = 0.0;  // also the period of a sinusoid trial
  // sinusoid: offset + amplitude sin(2 pi t / period + phase), one period per trial
  double amplitude = 0.0;
  double phase_rad = 0.0;
  // step: start_m until step_time_s, start_m + amplitude from then on, for duration_s
  double step_time_s = 0.0;
  // file: the reference at every sample (m, or the LTI plant's unit), read at load
  std::string file;
  int column = 1;  // of the file's value columns (after time_s), 1-based
  std::vector<double> samples_m;
};

enum class Task { kTrack, kIdentifyRipple, kTunePid };

// Section 2.3: spectrum of the control signal against position.
struct IdentificationConfig {
  double spacing_m = 1e-4;  // uniform position grid the control signal is put on
  double settle_s = 5.0;    // start-up transient left out of the analysis
  int peaks = 3;            // dominant frequency and the next ones reported
  int zero_pad_factor = 8;
};

// Section 3.4's schemes: ILC-only, RBF-only, RBF-ILC (3.9).
enum class LearningLaw { kNone, kPTypeIlc, kRbf, kRbfIlc, kRepetitiveControl, kPredictiveIlc, kFilteredIlc, kGradientIlc,
                         kNormOptimalIlc,
                         kModelFreeIlc };

// Chapter 6's predictive ILC (6.20), designed on a nominal model of the plant.
struct PredictiveConfig {
  int horizon = 4;          // h
  double gamma = 0.05;      // input weight
  bool riccati = false;     // structured O(N) solve instead of the dense lifted inverse
  LtiConfig nominal;        // the model the law is designed on (default: the plant's own)
  double observer_gain = 0.0;  // > 0: the observer variant (6.21)-(6.23)
};

// What a trial-to-trial law adjusts: the reference (chapters 3, 4) or the input (5, 6).
enum class LearningTarget { kReference, kFeedforward };

// Chapter 5's RC law (5.3) with the time shift N-bar = T - N of the assumed delay.
struct RepetitiveConfig {
  double gain = 0.0;             // gamma
  double assumed_delay_s = 0.0;  // L-bar of Figure 5.2 (0 with usual: true)
  bool usual = false;            // N-bar = 0: the usual RC of Figure 5.1
  bool initial_input_is_reference = false;  // cycle 1's input: the reference itself, or zero
};

struct RbfConfig {
  int centres = 101;        // L, spread evenly over [0, T_p]
  double spread_s = 0.042;  // sigma
  double gain = 0.015;      // gamma of (3.6)
};

// The supervisor's guard on learning: an update is never applied when it is non-finite,
// when the trial it was learned from had an error beyond max_error_growth times trial 1's,
// or when it would command a reference beyond the end stops (an input beyond input_max);
// the last good update stays.
struct LearningGuard {
  double max_error_growth = 10.0;  // e_RMS of the trial / e_RMS of trial 1
};

// The filtered ILC u_{i+1} = Q (u_i + L e_i) (learning/filtered_ilc.hpp).
struct FilteredIlcConfig {
  double gamma_p = 0.0;  // L: gain on e(t + lead)
  double gamma_d = 0.0;  // L: gain on e(t + lead) - e(t + lead - 1) (PD-type); 0: P-type
  int lead = 1;          // L's phase lead, samples
  int q_order = 0;       // Q: zero-phase Butterworth order; 0: no Q-filter
  double q_cutoff_hz = 0.0;
  bool model_inverse = false;  // L = gamma_p times the inverse (ZPETC) of `nominal` instead
  LtiConfig nominal;           // model_inverse: the model inverted (the plant's own)
};

// Gradient ILC u_{i+1} = u_i + beta G^T e_i on a nominal LTI model (learning/gradient_ilc.hpp).
struct GradientIlcConfig {
  double beta = 0.0;  // step size; monotonic for 0 < beta < 2 / sigma_max(G)^2
  LtiConfig nominal;  // the model G^T is taken of (default: the plant's own)
};

// Norm-optimal ILC: u_{i+1} minimises q |e_{i+1}|^2 + r |u_{i+1} - u_i|^2 + s |u_{i+1}|^2 on a
// nominal LTI model (learning/norm_optimal_ilc.hpp).
struct NormOptimalIlcConfig {
  double q_weight = 1.0;  // error weight q > 0
  double r_weight = 0.0;  // input-change weight r > 0: smaller learns faster, larger is more robust
  double s_weight = 0.0;  // input weight s >= 0: > 0 biases the fixed point (e does not vanish)
  LtiConfig nominal;      // the model the law is designed on (default: the plant's own)
};

// Model-free gradient ILC a_{k+1} = a_k + (beta/alpha) T (y(a_hat + alpha T e_k) - y(a_hat))
// (learning/model_free_ilc.hpp): three trials per iteration, no model.
struct ModelFreeIlcConfig {
  double alpha = 0.0;  // probe scale: signal units per error unit
  double beta = 0.0;   // step size, as the gradient ILC's
};

// learning.cross_coupling: two axes' synchronisation error e1 - e2 learned besides each axis'
// own law, with its own L (gain, lead) and Q (learning/cross_coupled_ilc.hpp).
struct CrossCouplingConfig {
  bool enabled = false;
  double gamma_p = 0.0;
  int lead = 1;
  int q_order = 0;  // 0: no Q-filter
  double q_cutoff_hz = 0.0;
};

struct LearningConfig {
  LearningLaw law = LearningLaw::kNone;
  LearningGuard guard;
  // learning.accept: asymptotic lets a law that is only asymptotically convergent run when
  // its predicted worst growth over the run stays within guard.max_error_growth.
  bool accept_asymptotic = false;
  double gain = 0.0;      // ILC gain K of (3.8)
  int shift_steps = 1;
  LearningTarget target = LearningTarget::kReference;
  RbfConfig rbf;
  RepetitiveConfig rc;
  PredictiveConfig predictive;
  FilteredIlcConfig filtered;
  GradientIlcConfig gradient;
  NormOptimalIlcConfig norm_optimal;
  ModelFreeIlcConfig model_free;
  CrossCouplingConfig cross_coupling;

  bool has_ilc() const { return law == LearningLaw::kPTypeIlc || law == LearningLaw::kRbfIlc; }
  bool has_rbf() const { return law == LearningLaw::kRbf || law == LearningLaw::kRbfIlc; }
};

// Chapter 4's procedure: ILC trials, the fit, then three validation trials: the tuned PID
// alone on the reference, then PID1 and the tuned PID on a step-setpoint sequence.
struct TuningConfig {
  int ilc_trials = 20;
  std::vector<double> steps_m;  // set-points of the step sequence, each held step_hold_s
  double step_hold_s = 0.5;
  double fit_from_s = -1.0, fit_to_s = -1.0;  // a fit window (not the thesis'); < 0: the whole cycle
  // equivalent: both (not the thesis'): also the nonlinear equivalent (learning/nonlinear_equivalent.hpp),
  // with J ripple harmonics at the plant's ripple pitch, validated alone in a fourth trial.
  bool nonlinear_equivalent = false;
  int ripple_harmonics = 1;
  double ripple_period_m = 0.0;  // the plant's (lpm: ripple.period_m; pmlm: its first harmonic's)
  static constexpr int kValidationTrials = 3;  // without the nonlinear equivalent
  int validation_trials() const { return kValidationTrials + (nonlinear_equivalent ? 1 : 0); }
};

struct SupervisorConfig {
  double artificial_delay_s = 0.0;  // fault injection: slow learner (tests, demos)
};

enum class Transport { kSharedMemoryAndUdp, kUdp };

// How participants find each other (DEPLOY.md).
enum class Discovery {
  kMulticast,  // SPDP multicast on the allowed interfaces (Fast DDS' default)
  kUnicast,    // multicast off; initial peers only
  kServer,     // client of a Fast DDS Discovery Server
};

// DDS Security with Fast DDS' builtin plugins (SECURITY.md). Each node uses
// <pki_dir>/<role>/{cert.pem,key.pem,permissions.p7s} and the shared
// <pki_dir>/{ca.pem,governance.p7s}, as scripts/make-demo-pki lays them out.
struct SecurityConfig {
  bool enabled = false;
  std::string pki_dir;
};

// Deployment, not experiment: this section is left out of the config digest, so each
// host may name its own interfaces and peers.
// How this host runs the servo nodes in timing: realtime (deployment, like dds:).
struct RealtimeConfig {
  int fifo_priority = 40;  // above ordinary processes, below the kernel's own (50, 99)
  // Keep every CPU out of its idle state while the loop runs (/dev/cpu_dma_latency = 0 and a
  // SCHED_IDLE poller per CPU): a halted CPU, above all a virtual one, can wake a
  // millisecond late (BENCHMARKS.md section 7).
  bool keep_cpus_awake = true;
  // The one CPU the servo path (the plant's clock thread, both nodes' DDS threads) runs on;
  // -1: any. One CPU means no wake-up has to cross to another (BENCHMARKS.md section 7).
  int servo_cpu = -1;
  // With a port P (1024-65534): the servo readers get a receive thread of their own, one
  // priority above the nodes' other DDS threads, on UDP port P (plant) and P+1 (controller)
  // of the first dds.interfaces address, and the plant's clock thread that priority too, so
  // no other topic's sample is processed ahead of a servo sample. -1: off.
  int servo_receive_port = -1;
};

// gantry: the two axes coupled by a cross beam (plant/gantry_plant.hpp); each axis' plant
// section is its motor and carriage.
struct GantryConfig {
  bool enabled = false;
  plant::GantryParameters beam;
};

// How the plant runs distributed: one node for every axis, or one node per axis (one per
// drive, as a gantry's two amplifiers), each publishing its own axis' measurement.
enum class PlantNodes { kOne, kPerAxis };

// What a node does with a sample whose writer is not the peer it expects on that topic
// (SECURITY.md, "Foreign writers"): drop it and warn, drop it and fail the run, or use it
// as any other (no check: e.g. a drive node that writes from a participant of its own).
enum class ForeignWriterPolicy { kWarn, kFail, kIgnore };
const char* foreign_writer_policy_name(ForeignWriterPolicy p);

struct DdsConfig {
  int domain_id = 0;
  Transport transport = Transport::kSharedMemoryAndUdp;
  // Addresses UDP may use; the default keeps every packet on this machine.
  std::vector<std::string> interfaces{"127.0.0.1"};
  Discovery discovery = Discovery::kMulticast;
  std::vector<std::string> peers;  // kUnicast: the other hosts' addresses
  std::string server_address;      // kServer: where the discovery server listens
  int server_port = 11811;
  int server_id = 0;               // the server's id (fastdds discovery -i)
  SecurityConfig security;
  double stall_timeout_s = 10.0;   // longest wait for the next servo sample
  double trial_timeout_s = 300.0;  // longest wait for a trial record or learning update
  // > 0: a controller presumed dead may be replaced: the plant holds its safe state that
  // long for a controller to resume the run from the last completed trial (iterum run
  // restarts a killed one). 0: the run ends.
  double controller_resume_s = 0.0;
  std::string profiles_file;       // optional Fast DDS XML profiles
  int participant_id = -1;         // RTPS participant id (ports); -1: the first free one
  PlantNodes plant_nodes = PlantNodes::kOne;
  // Default: warn on an open domain, fail with DDS Security (there a foreign writer holds a
  // valid identity with the right to write the topic: a deployment mistake to stop at).
  ForeignWriterPolicy foreign_writers = ForeignWriterPolicy::kWarn;
  // A node that dropped more samples than this (invalid, stale, foreign, late) is a warning.
  int dropped_samples_warn = 10;
};

// A figure the thesis gives for this experiment, and how to read ours from the results
// (report.md's and REPRODUCTION.md's "thesis vs ours"). `ours` is TERM or TERM / TERM,
// TERM = [EXPERIMENT::](e_max|e_rms)@(N|last) or [EXPERIMENT::]FILE.json:/json/pointer;
// EXPERIMENT names a sibling results directory of the same `iterum reproduce` run.
struct ThesisFigure {
  std::string label;
  std::string source;  // where the thesis gives it, e.g. "section 3.4.1"
  double value = 0.0;  // the thesis' figure
  std::string ours;
  std::string unit;
  enum class Check { kValue, kAbove, kBelow, kCalibrated } check = Check::kValue;
  double tolerance = 0.10;  // relative: within it "reproduced", within 3x "close"
  std::string note;         // why ours differs, where it does
};

struct ThesisConfig {
  int chapter = 0;
  std::string section;  // e.g. "3.4"
  std::vector<ThesisFigure> figures;
};

struct OutputConfig {
  std::string unit = "um";
  double scale = 1e6;  // metres -> output unit ("1": an LTI plant's own unit, unscaled)
};
// Metres -> `unit` (experiment.output_unit: um, mm, m; anything else, e.g. "1": 1).
double output_scale(const std::string& unit);

// What the signals are called in files, plots, reports and the monitor (signals:). The
// output's unit is OutputConfig's; the input's is only a label (the plant's input is in
// its own unit: V for the motors' amplifiers).
struct SignalNames {
  std::string output = "position";  // the measured output y
  std::string input = "control";    // the plant's input u (the controller's command)
  std::string input_unit = "V";
};

struct ExperimentConfig {
  std::string source_file;
  std::string name;
  Task task = Task::kTrack;
  int trials = 0;
  TimingMode timing = TimingMode::kLockstep;
  double sample_time_s = 0.0;
  OutputConfig output;
  SignalNames signals;
  PlantConfig plant;
  GantryConfig gantry;
  ControllerConfig controller;
  TrajectoryConfig trajectory;
  IdentificationConfig identification;
  TuningConfig tuning;
  LearningConfig learning;
  SupervisorConfig supervisor;
  DdsConfig dds;
  RealtimeConfig realtime;
  ThesisConfig thesis;

  std::string as_run_yaml;      // the configuration as run (overrides applied)
  std::uint64_t digest = 0;     // FNV-1a of as_run_yaml; nodes refuse a different one

  // Several axes (axes: in the config): each axis' own config, the top-level sections with
  // that axis' overrides merged in (plant, controller, trajectory, signals, learning); this
  // config is then axis 0's. Empty for one axis. axis_name is "" for one axis.
  std::vector<ExperimentConfig> axis_configs;
  std::string axis_name;
  int axis_index = 0;

  // Samples per trial, k = 0..N with N = period / h (both ends included).
  int samples_per_trial() const;
  double period_s() const;
  int axes() const { return axis_configs.empty() ? 1 : static_cast<int>(axis_configs.size()); }
  const ExperimentConfig& axis(int a) const { return axis_configs.empty() ? *this : axis_configs[static_cast<std::size_t>(a)]; }
  // Two axes that move together (a gantry, or a law that learns their skew): their
  // synchronisation error e1 - e2 is reported beside each axis' error.
  bool synchronised() const { return axes() == 2 && (gantry.enabled || learning.cross_coupling.enabled); }
};

// "a.b.c=value" overrides, applied before validation (value parsed as YAML).
using Overrides = std::vector<std::pair<std::string, std::string>>;
Overrides parse_overrides(const std::vector<std::string>& assignments);  // throws ConfigError

ExperimentConfig load_config(const std::string& path, const Overrides& overrides = {});

// Only the thesis: section of a config (e.g. a results directory's config.yaml, whose
// relative paths no longer resolve); validated as load_config does.
ThesisConfig load_thesis_section(const std::string& path);

// The reference of every key (iterum check --schema): one Markdown table of key path, type,
// default, unit, description, constraint and when the key is read. The sections declare
// their keys beside their readers (core/config_*.cpp, machinery in core/schema.hpp).
std::string schema_reference();

const char* timing_name(TimingMode m);

}  // namespace iterum::config
