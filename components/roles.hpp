// The node roles without their transport: what the plant and controller nodes do with
// each sample. The DDS nodes and the in-process runner drive these same objects, which
// is what makes the two modes bit-identical. No DDS, no files, no clocks here.
#pragma once

#include <Eigen/Core>

#include "components/config.hpp"
#include <optional>

#include "learning/pd_feedforward.hpp"
#include "learning/rbf_network.hpp"
#include "plant/pmlm_plant.hpp"

namespace iterum::roles {

// What a learning law hands the controller for one trial. Empty vectors: no adjustment.
struct LearningUpdate {
  int apply_to_trial = 1;
  int based_on_trial = 0;  // 0: the initial (empty) update
  Eigen::VectorXd reference_offset_m;
  Eigen::VectorXd feedforward_V;
};

// One trial as the controller saw it, sample k = 0..N.
struct TrialData {
  int trial = 0;
  int applied_update_trial = 0;  // based_on_trial of the update applied in this trial
  int held_actuations = 0;       // real-time mode: late actuations the plant held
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

// Hardware-interface role: owns the simulated drive.
class PlantRole {
 public:
  explicit PlantRole(const config::ExperimentConfig& cfg);
  void begin_trial(int trial);  // resets the state when the config asks for it
  double measure_m() const { return plant_.position_m(); }
  void apply(double control_V) { plant_.step(control_V); }
  const plant::PmlmPlant& model() const { return plant_; }

 private:
  plant::PmlmPlant plant_;
  plant::PmlmState initial_;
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

 private:
  int n_;
  learning::PdFeedforwardController pd_;
  // Online RBF of section 3.2.1: adapts per sample (3.6) inside the servo loop, so it
  // lives here; its weights carry over from trial to trial.
  std::optional<learning::RbfNetwork> rbf_;
  Eigen::VectorXd model_feedforward_V_;  // inverse-model feedforward along x_d, precomputed
  TrialData record_;
};

// True when an update fits a trial of n samples (empty vectors mean "none").
bool update_fits(const LearningUpdate& u, Eigen::Index n);

}  // namespace iterum::roles
