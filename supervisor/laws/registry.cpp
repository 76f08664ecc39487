// The registry of learning laws: the config's learning.law to a factory and a convergence
// check. One line per law; the PID tuner (task: tune_pid) wraps whichever law it learns with.
#include <stdexcept>

#include "supervisor/laws/laws.hpp"

#include "learning/lifted_model.hpp"

namespace iterum::supervisor {
namespace {

struct LawEntry {
  config::LearningLaw law;
  std::unique_ptr<LearningLaw> (*make)(const config::ExperimentConfig&);  // nullptr: learns nothing between trials
  ConvergenceReport (*check)(const config::ExperimentConfig&);           // nullptr: no condition
};

const LawEntry kLaws[] = {
    {config::LearningLaw::kNone, nullptr, nullptr},
    {config::LearningLaw::kRbf, nullptr, nullptr},  // the controller's online RBF (3.6) only
    {config::LearningLaw::kPTypeIlc, laws::make_p_type_ilc, check_p_type},
    {config::LearningLaw::kRbfIlc, laws::make_p_type_ilc, check_p_type},  // (3.9): the ILC half; RBF in the controller
    {config::LearningLaw::kRepetitiveControl, laws::make_repetitive_control, check_repetitive},
    {config::LearningLaw::kPredictiveIlc, laws::make_predictive_ilc, check_predictive},
    {config::LearningLaw::kFilteredIlc, laws::make_filtered_ilc, laws::check_filtered_ilc},
    {config::LearningLaw::kGradientIlc, laws::make_gradient_ilc, laws::check_gradient_ilc},
    {config::LearningLaw::kNormOptimalIlc, laws::make_norm_optimal_ilc, laws::check_norm_optimal_ilc},
    {config::LearningLaw::kModelFreeIlc, laws::make_model_free_ilc, laws::check_model_free_ilc},
};

const LawEntry& entry(const config::ExperimentConfig& cfg) {
  for (const auto& e : kLaws) {
    if (e.law == cfg.learning.law) return e;
  }
  throw std::invalid_argument("no learning law registered for this learning.law");
}

}  // namespace

std::unique_ptr<LearningLaw> make_learning_law(const config::ExperimentConfig& cfg) {
  const LawEntry& e = entry(cfg);
  if (cfg.axes() > 1) {  // config: task track
    if (!e.make) return nullptr;
    std::unique_ptr<LearningLaw> axes = laws::make_per_axis(cfg, e.make);
    if (cfg.learning.cross_coupling.enabled) return laws::make_cross_coupled(cfg, std::move(axes));
    return axes;
  }
  std::unique_ptr<LearningLaw> law = e.make ? e.make(cfg) : nullptr;
  if (cfg.task == config::Task::kTunePid) return laws::make_pid_tuner(cfg, std::move(law));
  return law;
}

namespace {
int severity(const ConvergenceReport& r) {
  return !r.applies ? 0 : !r.converges ? 3 : r.verdict == Verdict::kMonotonic ? 1 : 2;
}
}  // namespace

ConvergenceReport law_convergence(const config::ExperimentConfig& cfg) {
  const LawEntry& e = entry(cfg);
  if (!e.check) return ConvergenceReport{};
  if (cfg.plant.external && !cfg.plant.has_model) {
    ConvergenceReport r;  // applies = false: nothing is claimed
    r.warnings.push_back("plant.type external without plant.model: no convergence condition can be checked "
                         "(give plant.model to have one)");
    return r;
  }
  if (cfg.axes() == 1) return e.check(cfg);
  if (cfg.synchronised()) return check_synchronised(cfg);  // the coupled map, not one axis at a time
  // Independent axes: the run is as good as its worst axis; that one's report, with every
  // axis' verdict among the warnings.
  ConvergenceReport worst;
  int worst_axis = -1;
  std::vector<std::string> lines;
  for (int a = 0; a < cfg.axes(); ++a) {
    ConvergenceReport r = e.check(cfg.axis(a));
    lines.push_back("axis " + cfg.axis(a).axis_name + ": " + verdict_name(r.verdict) +
                    (r.applies ? ", worst growth " + std::to_string(r.worst_growth) : ""));
    if (worst_axis < 0 || severity(r) > severity(worst) ||
        (severity(r) == severity(worst) && r.worst_growth > worst.worst_growth)) {
      worst = std::move(r);
      worst_axis = a;
    }
  }
  for (auto& w : worst.warnings) w = "axis " + cfg.axis(worst_axis).axis_name + ": " + w;
  worst.warnings.insert(worst.warnings.begin(), lines.begin(), lines.end());
  return worst;
}

namespace laws {

NominalLti nominal_lti(const config::LtiConfig& model, const config::ExperimentConfig& cfg, const char* law) {
  plant::LtiPlantOptions o;
  o.input_delay_s = model.input_delay_s;
  const plant::LtiPlant p(model.model, cfg.sample_time_s, o);
  NominalLti n;
  n.d = p.delay_free_realisation();  // discrete, delay as states
  n.g.resize(cfg.samples_per_trial());
  p.markov_parameters(n.g);
  n.relative_degree = learning::relative_degree_of(n.g);
  if (n.relative_degree == 0 || n.relative_degree >= cfg.samples_per_trial()) {
    throw std::invalid_argument(std::string(law) + ": the nominal model's relative degree does not fit the trial");
  }
  return n;
}

NominalLti loop_nominal(const config::ExperimentConfig& cfg, const char* law) {
  NominalLti n;
  if (!learned_response(cfg, n.g)) throw std::invalid_argument(std::string(law) + ": the plant has no linear part to learn on");
  n.relative_degree = learning::relative_degree_of(n.g);
  if (n.relative_degree == 0 || n.relative_degree >= n.g.size()) {
    throw std::invalid_argument(std::string(law) + ": the loop's relative degree does not fit the trial");
  }
  const learning::MarkovRealisation m = learning::realise_markov(n.g);
  if (!m.ok) throw std::invalid_argument(std::string(law) + ": the loop's linear part: " + m.why);
  n.d.A = m.A;
  n.d.B = m.B;
  n.d.C = m.C;
  return n;
}

void append(std::vector<double>& out, const Eigen::VectorXd& v) {
  out.push_back(static_cast<double>(v.size()));
  out.insert(out.end(), v.data(), v.data() + v.size());
}

Eigen::VectorXd take(const std::vector<double>& in, std::size_t& at) {
  if (at >= in.size()) throw std::invalid_argument("learning law: saved state too short");
  const double n = in[at];
  if (!(n >= 0.0) || n > static_cast<double>(in.size() - at - 1)) {
    throw std::invalid_argument("learning law: saved state of another shape");
  }
  const auto size = static_cast<Eigen::Index>(n);
  Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(in.data() + at + 1, size);
  at += 1 + static_cast<std::size_t>(size);
  return v;
}

}  // namespace laws
}  // namespace iterum::supervisor
