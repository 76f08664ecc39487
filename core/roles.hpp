// The node roles without their transport: what the plant and controller nodes do with
// each sample. The DDS nodes and the in-process runner drive these same objects, which
// is what makes the two modes bit-identical. No DDS, no files, no clocks here.
#pragma once

#include <Eigen/Core>

#include "core/config.hpp"
#include <optional>

#include "learning/adaptive_ripple_feedforward.hpp"
#include "learning/pid_controller.hpp"
#include "learning/rbf_network.hpp"
#include "learning/trajectory.hpp"
#include <memory>
#include <vector>

#include "plant/measurement_noise.hpp"
#include "plant/plant.hpp"

namespace iterum::roles {

// What a learning law hands the controller for one trial. Empty vectors: no adjustment.
// With several axes each vector holds the axes one after another (axis 0's samples, then
// axis 1's, ...; pid_gains three per axis), as the IDL's LearningUpdate.
struct LearningUpdate {
  int apply_to_trial = 1;
  int based_on_trial = 0;  // 0: the initial (empty) update
  Eigen::VectorXd reference_offset_m;
  Eigen::VectorXd feedforward_V;
  // Chapter 4's third phase: new feedback gains from this trial on (empty: keep), and a
  // reference replacing x_d for this trial (empty: x_d), e.g. a step-setpoint sequence.
  Eigen::VectorXd pid_gains;
  Eigen::VectorXd reference_m;
};

// One trial as the controller saw it, sample k = 0..N.
// What the plant's limits did in one trial (safety: counted, reported, never silent).
struct LimitCounts {
  int saturated = 0;  // samples whose input was clipped to the input or force limit
  int end_stop = 0;   // samples the axis spent against an end stop
};

// With several axes each signal holds the axes one after another (axis 0's samples 0..N,
// then axis 1's, ...), as the IDL's TrialRecord; axis_slice() takes one out.
struct TrialData {
  int trial = 0;
  int axes = 1;
  int applied_update_trial = 0;  // based_on_trial of the update applied in this trial
  int held_actuations = 0;       // real-time mode: late actuations the plant held
  LimitCounts limits;            // the plant's, this trial
  double wall_time_s = 0.0;      // filled in by whoever has a clock
  Eigen::VectorXd reference_m;         // x_d
  Eigen::VectorXd reference_offset_m;  // x_ILC: the learned offset the supervisor sent
  Eigen::VectorXd rbf_offset_m;        // x_RBF: the controller's online RBF output (3.3)
  Eigen::VectorXd position_m;
  Eigen::VectorXd feedback_V;
  Eigen::VectorXd feedforward_V;       // model or adaptive feedforward plus learned feedforward
  Eigen::VectorXd control_V;           // the controller's command
  Eigen::VectorXd applied_V;           // what the plant applied over [t_k, t_k+1): after its limits,
                                       // held or latched (0 at the last sample: nothing is applied after it)
  Eigen::MatrixXd estimates;           // per sample, online parameter estimates (empty if none)

  Eigen::Index samples() const { return position_m.size(); }  // all axes'
  Eigen::Index samples_per_axis() const { return position_m.size() / axes; }
  // x'_d of (3.9): what the feedback controller tracked
  Eigen::VectorXd adjusted_reference_m() const { return reference_m + reference_offset_m + rbf_offset_m; }
  Eigen::VectorXd error_m() const { return reference_m - position_m; }  // e = x_d - x
};

// One axis of a trial: axis a's samples of every signal (a copy), a one-axis TrialData.
TrialData axis_slice(const TrialData& d, int a);
// Axis a's part of a stacked update of `axes` axes (empty vectors stay empty).
LearningUpdate axis_slice(const LearningUpdate& u, int a, int axes);
// One update of every axis from each axis' own (all of one trial; empty vectors: none, which
// becomes zeros where another axis has values).
LearningUpdate stacked(const std::vector<LearningUpdate>& per_axis, Eigen::Index samples_per_axis);

// One simulated axis' signal chain around its axis of the drive's model (a PMLM, or an LTI
// plant whose output is in its own unit; the "_m" names below then mean that unit): its
// limits, sensor noise, disturbances and initial-state error. PlantRole drives one per axis.
class AxisPlant {
 public:
  AxisPlant(const config::ExperimentConfig& axis_cfg, int axis);

  // Resets the axis when the config asks for it (not before the first trial).
  void begin_trial(plant::MultiAxisPlant& model);
  void reset(plant::MultiAxisPlant& model);  // back to the initial state, one error draw
  // The sensor's reading of the output: call once per sample (noise draws advance).
  double measure_m(const plant::MultiAxisPlant& model);
  // The input the model gets for the command (the rail's clipping); `applied` is what the
  // amplifier applied (u, or its limit).
  double limit(double control_V, double& applied);
  // After the model's step: the limits counted, the end stops enforced.
  void after_step(plant::MultiAxisPlant& model);
  const LimitCounts& limit_counts() const { return counts_; }  // since begin_trial

 private:
  int axis_;
  config::PlantLimits limits_;
  LimitCounts counts_;
  plant::MeasurementNoise noise_;
  plant::MeasurementNoise initial_error_;  // initial-state error drawn at each reset
  config::Disturbance output_disturbance_, input_disturbance_;
  double sample_time_s_ = 0.0;
  long sample_ = 0;  // samples since the plant was last reset, for the disturbances
  bool reset_;
  bool started_ = false;
  bool saturated_ = false;  // the last limit() clipped
};

// Hardware-interface role: owns the simulated drive, every axis of it: the model of all
// axes (core/plants.hpp: independent, or coupled as a gantry) and each axis' signal chain.
class PlantRole {
 public:
  explicit PlantRole(const config::ExperimentConfig& cfg);
  PlantRole(const PlantRole& other);  // a snapshot: the model's whole state is cloned
  PlantRole& operator=(const PlantRole& other);
  PlantRole(PlantRole&&) noexcept = default;
  PlantRole& operator=(PlantRole&&) noexcept = default;
  ~PlantRole() = default;
  int axes() const { return static_cast<int>(axes_.size()); }

  void begin_trial(int trial);
  // One axis (axes() == 1): the sensor's reading; the input through the limits, returning
  // what was applied.
  double measure_m() {
    double y;
    measure(&y);
    return y;
  }
  double apply(double control_V) {
    double applied;
    apply(&control_V, &applied);
    return applied;
  }
  // Every axis: y[a], and u[a] applied (applied[a] what the amplifier put out).
  void measure(double* y_m);
  void apply(const double* u, double* applied);
  // Since begin_trial, summed over the axes (a sample two axes clip counts twice).
  LimitCounts limit_counts() const;

 private:
  std::unique_ptr<plant::MultiAxisPlant> model_;
  std::vector<AxisPlant> axes_;
  std::vector<double> input_;  // the model's inputs of one step, sized once
};

// One axis' controller: standard controller of section 3.4 with the learned reference
// offset and feedforward of the current trial, recording into its part of the trial's
// record (samples [offset, offset + n)). ControllerRole drives one per axis.
class AxisController {
 public:
  AxisController(const config::ExperimentConfig& axis_cfg, TrialData& record, Eigen::Index offset);
  // `update` is every axis' (stacked, as ControllerRole's); this axis takes its part.
  void begin_trial(const LearningUpdate& update, int axis, int axes);
  double step(int k, double position_m);  // u_k from y_k; records the sample
  bool has_estimates() const { return adaptive_.has_value(); }
  Eigen::VectorXd current_estimates() const;
  int feedforward_rejections() const { return feedforward_rejections_; }

 private:
  int n_;
  Eigen::Index o_;  // this axis' first sample in the record
  learning::PidController pid_;
  std::vector<learning::TrajectoryPoint> desired_;
  // Chapter 2's "smart device" (Figure 2.6): per sample it needs u and x at once, so it
  // runs inside the servo loop; θ̂ and P carry over from trial to trial.
  std::optional<learning::AdaptiveRippleFeedforward> adaptive_;
  double previous_control_V_ = 0.0;
  int feedforward_rejections_ = 0;
  Eigen::VectorXd learned_feedforward_V_;
  // Online RBF of section 3.2.1: adapts per sample (3.6) inside the servo loop, so it
  // lives here; its weights carry over from trial to trial.
  std::optional<learning::RbfNetwork> rbf_;
  TrialData* record_;
  Eigen::VectorXd model_feedforward_V_;  // fixed inverse-model feedforward along x_d
  Eigen::VectorXd desired_position_m_;   // x_d
};

// Controller role: one AxisController per axis, one record of the trial (the axes one after
// another). All buffers are sized once at construction.
class ControllerRole {
 public:
  explicit ControllerRole(const config::ExperimentConfig& cfg);
  ControllerRole(const ControllerRole&) = delete;  // the axes point into record_
  ControllerRole& operator=(const ControllerRole&) = delete;

  int samples_per_trial() const { return n_; }
  int axes() const { return static_cast<int>(axes_.size()); }
  // Throws std::invalid_argument when the update's vectors have the wrong length
  // (the nodes validate samples before they get here).
  void begin_trial(int trial, const LearningUpdate& update);
  // One axis: u_k from y_k; records the sample (the applied input stays unrecorded: 0).
  double step(int k, double position_m) { return axes_[0].step(k, position_m); }
  // Every axis: u[a] from y[a]; applied_previous[a] is what the plant applied over the
  // previous period [t_k-1, t_k) (ignored at k = 0), recorded as the previous sample's.
  void step(int k, const double* y_m, const double* applied_previous, double* u);
  TrialData& record() { return record_; }
  const TrialData& record() const { return record_; }
  // Hands the finished trial's record out in exchange for `spare` (a record of this
  // controller's sizes, e.g. an earlier one), whose buffers the next trial fills: O(1),
  // no copy, so the next trial can start at once. Throws std::invalid_argument on other sizes.
  void take_record(TrialData& spare);

  // Online estimates (chapter 2's θ̂ = [a b A1 A2]) of axis 0; empty names when there are none.
  bool has_estimates() const { return axes_[0].has_estimates(); }
  Eigen::VectorXd current_estimates() const { return axes_[0].current_estimates(); }
  int feedforward_rejections() const;

 private:
  int n_;
  TrialData record_;
  std::vector<AxisController> axes_;
};

// x_d, its velocity and acceleration at every sample of a trial, k = 0..N.
std::vector<learning::TrajectoryPoint> desired_trajectory(const config::ExperimentConfig& cfg);

// Names of the online estimates a controller configured so produces (empty: none).
std::vector<std::string> estimate_names(const config::ExperimentConfig& cfg);

// True when an update fits a trial of n samples per axis (empty vectors mean "none").
bool update_fits(const LearningUpdate& u, Eigen::Index n, int axes = 1);

}  // namespace iterum::roles
