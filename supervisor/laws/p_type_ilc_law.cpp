// P-type ILC (3.7)-(3.8) through the LearningLaw interface: on the reference offset
// (chapters 3 and 4: the drive's users may change the reference only) or on the learned
// feedforward (the same law on the input).
#include "supervisor/laws/laws.hpp"

#include "learning/p_type_ilc.hpp"

namespace iterum::supervisor::laws {
namespace {

class PTypeIlcLaw final : public LearningLaw {
 public:
  explicit PTypeIlcLaw(const config::ExperimentConfig& cfg)
      : ilc_(cfg.learning.gain, cfg.learning.shift_steps),
        on_reference_(cfg.learning.target == config::LearningTarget::kReference) {}

  Outcome update(const TrialInput& in, roles::LearningUpdate& next, std::string* why) override {
    const Eigen::Index n = in.data.samples();
    learning::UpdateStatus status;
    if (on_reference_) {
      next.reference_offset_m.resize(n);  // (3.8) on the reference offset actually applied
      status = ilc_.update(in.data.reference_offset_m, in.data.error_m(), next.reference_offset_m);
    } else {
      next.feedforward_V.resize(n);  // the same law on the learned input
      status = ilc_.update(in.applied_feedforward, in.data.error_m(), next.feedforward_V);
    }
    return outcome(status, why);
  }

 private:
  learning::PTypeIlc ilc_;
  bool on_reference_;
};

}  // namespace

std::unique_ptr<LearningLaw> make_p_type_ilc(const config::ExperimentConfig& cfg) {
  return std::make_unique<PTypeIlcLaw>(cfg);
}

}  // namespace iterum::supervisor::laws
