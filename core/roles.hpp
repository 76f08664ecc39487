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

#include "plant/measurement_noise.hpp"
#include "plant/plant.hpp"

namespace iterum::roles {

// What a learning law hands the controller for one trial. Empty vectors: no adjustment.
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

struct TrialData {
  int trial = 0;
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
  Eigen::VectorXd control_V;
  Eigen::MatrixXd estimates;           // per sample, online parameter estimates (empty if none)

  Eigen::Index samples() const { return position_m.size(); }
  // x'_d of (3.9): what the feedback controller tracked
  Eigen::VectorXd adjusted_reference_m() const { return reference_m + reference_offset_m + rbf_offset_m; }
  Eigen::VectorXd error_m() const { return reference_m - position_m; }  // e = x_d - x
};

// Hardware-interface role: owns the simulated drive (a PMLM, or an LTI plant whose output
// is in its own unit; the "_m" names below then mean that unit).
class PlantRole {
 public:
  explicit PlantRole(const config::ExperimentConfig& cfg);
  PlantRole(const PlantRole& other);  // a snapshot: the model's whole state is cloned
  PlantRole& operator=(const PlantRole& other);
  PlantRole(PlantRole&&) noexcept = default;
  PlantRole& operator=(PlantRole&&) noexcept = default;
  ~PlantRole() = default;

  void begin_trial(int trial);  // resets the state when the config asks for it
  // The sensor's reading of the output: call once per sample (noise draws advance).
  double measure_m();
  // Applies u through the plant's limits (input saturation, force limit, end stops).
  void apply(double control_V);
  const LimitCounts& limit_counts() const { return counts_; }  // since begin_trial

 private:
  void enforce_end_stops();
  void reset_state();
  config::PlantLimits limits_;
  LimitCounts counts_;
  std::unique_ptr<plant::Plant> plant_;  // the configured model (core/plants.hpp)

  plant::MeasurementNoise noise_;
  plant::MeasurementNoise initial_error_;  // initial-state error drawn at each reset
  config::Disturbance output_disturbance_, input_disturbance_;
  double sample_time_s_ = 0.0;
  long sample_ = 0;  // samples since the plant was last reset, for the disturbances
  bool reset_;
  bool started_ = false;
};

// Controller role: standard controller of section 3.4 with the learned reference offset
// and feedforward of the current trial. All buffers are sized once at construction.
class ControllerRole {
 public:
  explicit ControllerRole(const config::ExperimentConfig& cfg);

  int samples_per_trial() const { return n_; }
  // Throws std::invalid_argument when the update's vectors have the wrong length
  // (the nodes validate samples before they get here).
  void begin_trial(int trial, const LearningUpdate& update);
  double step(int k, double position_m);  // u_k from y_k; records the sample
  TrialData& record() { return record_; }
  const TrialData& record() const { return record_; }
  // Hands the finished trial's record out in exchange for `spare` (a record of this
  // controller's sizes, e.g. an earlier one), whose buffers the next trial fills: O(1),
  // no copy, so the next trial can start at once. Throws std::invalid_argument on other sizes.
  void take_record(TrialData& spare);

  // Online estimates (chapter 2's θ̂ = [a b A1 A2]); empty names when there are none.
  bool has_estimates() const { return adaptive_.has_value(); }
  Eigen::VectorXd current_estimates() const;
  int feedforward_rejections() const { return feedforward_rejections_; }

 private:
  int n_;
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
  TrialData record_;
  Eigen::VectorXd model_feedforward_V_;  // fixed inverse-model feedforward along x_d
  Eigen::VectorXd desired_position_m_;   // x_d, when a trial's reference replaced it
};

// x_d, its velocity and acceleration at every sample of a trial, k = 0..N.
std::vector<learning::TrajectoryPoint> desired_trajectory(const config::ExperimentConfig& cfg);

// Names of the online estimates a controller configured so produces (empty: none).
std::vector<std::string> estimate_names(const config::ExperimentConfig& cfg);

// True when an update fits a trial of n samples (empty vectors mean "none").
bool update_fits(const LearningUpdate& u, Eigen::Index n);

}  // namespace iterum::roles
