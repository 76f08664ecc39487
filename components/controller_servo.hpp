// The controller's servo path (components/controller_node.cpp's ControllerServo): the
// answer to each measurement, computed on Fast DDS' receive thread. Internal to the
// controller node.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "components/dds.hpp"
#include "components/foreign_writers.hpp"
#include "components/loop_stats.hpp"
#include "components/messages.hpp"
#include "components/node_support.hpp"
#include "components/plant_parts.hpp"
#include "core/roles.hpp"

namespace iterum::nodes {

// The servo answer runs on Fast DDS' receive thread, inside the measurement reader's
// callback: a thread hand-off less per step (BENCHMARKS.md section 6). The node's thread
// arms it for a trial and waits for the trial's last step. Everything here is guarded by
// m_, so the callback and the node's thread never touch the controller at once; only the
// callback takes from the reader (the node's thread would otherwise wait for Fast DDS'
// reader lock while holding m_, which the callback may be waiting for). Both timings.
// A step is answered once every plant node's part of it has arrived (one node of every
// axis, or one per axis: dds.plant_nodes); a node ahead of the others is queued.
class ControllerServo {
 public:
  ControllerServo(dds::Participant& part, const config::ExperimentConfig& cfg, std::uint64_t run, roles::ControllerRole& ctl,
                  dds::Reader<msg::Measurement>& meas_r, dds::Writer<msg::Actuation>& act_w, int answered,
                  WriterCensus& census);
  // Arms the servo for a trial: what arrived before it was armed is answered first.
  // (The controller has begun the trial.)
  void arm(int trial);
  // Until the armed trial's last step is answered (ok). A plant that sends nothing for
  // allowed_s(step) is presumed dead.
  template <class Beat, class Allowed>
  Outcome watch(int trial, Beat beat, Allowed allowed_s, const std::atomic<bool>& stop) {
    const Outcome o = watch_trial(
        watch_, [&](int k) { beat(k, dropped_.load()); }, allowed_s,
        [&] {
          std::lock_guard<std::mutex> lock(m_);
          trial_ = 0;
        },
        [&](int k) {
          return Outcome::failed("no measurement from " + missing_part(trial, k) + " (trial " + std::to_string(trial) +
                                 ", step " + std::to_string(k) + ") within " + std::to_string(allowed_s(k)) + " s");
        },
        stop);
    if (!o.ok()) return o;
    std::lock_guard<std::mutex> lock(m_);
    if (!failure_.empty()) return Outcome::failed(failure_);
    return {};
  }
  // Ends the armed trial now, failed (from the node's thread: a foreign writer under
  // dds.foreign_writers: fail).
  void fail(const std::string& why);
  // What the plant reported of the trial just answered (read before the next is armed).
  uint32_t held() const { return held_; }
  roles::LimitCounts limits() const { return limits_; }
  std::uint64_t dropped();
  // Several plant nodes: the spread of one step's parts' receptions (the last minus the
  // first), over the run. Read once the servo is done.
  std::size_t plant_nodes() const { return parts_.parts(); }
  components::LatencySummary skew() const { return skew_.run(); }

 private:
  // Whose part of (trial, step) has not arrived: "the plant", or "plant-y2".
  std::string missing_part(int trial, int step);
  // Every complete step of the armed trial, in order (with m_ held).
  void answer_complete();
  void answer(const components::AssembledStep& s);  // with m_ held; s is the awaited step, in y_, applied_
  // The part of the run's layout s carries, if valid (else parts_.parts()).
  std::size_t part_of(const msg::Measurement& s) const;
  void on_measurement();

  const config::ExperimentConfig& cfg_;
  const std::uint64_t run_;
  roles::ControllerRole& ctl_;
  dds::Reader<msg::Measurement>& meas_r_;
  WriterCensus& census_;  // the measurements' writers: the plant's only
  dds::Writer<msg::Actuation>& act_w_;
  dds::Writer<msg::ParameterEstimates> est_w_;
  msg::ParameterEstimates est_;
  const int n_;
  const std::size_t axes_;
  const int publish_every_;
  std::mutex m_;
  TrialWatch watch_;
  int trial_ = 0;     // trial being answered; 0 between trials
  int answered_ = 0;  // the last trial whose every step was answered
  int next_step_ = 0;
  std::string failure_;
  uint32_t held_ = 0;
  roles::LimitCounts limits_;
  std::atomic<std::uint64_t> dropped_{0};  // also read by the beat, outside the lock
  components::StepAssembly parts_;         // each plant node's parts of the steps not answered yet
  std::vector<std::string> part_roles_;    // whose each part is, for a failure
  std::vector<double> y_, applied_;        // the step answered, every axis
  components::LoopStats skew_;             // us, several plant nodes only
  msg::Measurement sample_;
  msg::Actuation a_;
  dds::Listening listening_;  // last: stopped before the members above go
};


}  // namespace iterum::nodes
