#include "core/plants.hpp"

#include <cmath>
#include <stdexcept>

#include "plant/gantry_plant.hpp"
#include "plant/lpm_plant.hpp"
#include "plant/lti_plant.hpp"
#include "plant/pmlm_plant.hpp"
#include "plant/two_inertia_plant.hpp"

namespace iterum::plants {
namespace {

// Thesis (3.10) / (2.1)-(2.3): the PMLM, starting from the configured position and speed.
class PmlmAxis final : public plant::Plant {
 public:
  PmlmAxis(const plant::PmlmParameters& p, double h, int substeps, plant::PmlmState initial)
      : model_(p, h, substeps), params_(p), h_(h), substeps_(substeps), initial_(initial) {}
  std::unique_ptr<Plant> clone() const override { return std::make_unique<PmlmAxis>(*this); }
  double output() const override { return model_.position_m(); }
  void step(double u) override { model_.step(u); }
  bool drive_limited() const override { return model_.force_limited(); }
  void reset(plant::MeasurementNoise& e) override {
    model_.reset({e.measure(initial_.position_m), initial_.velocity_m_s, 0.0});
  }
  bool motion(double& x, double& v) const override {
    x = model_.state().position_m;
    v = model_.state().velocity_m_s;
    return true;
  }
  void stop_at(double x) override { model_.reset({x, 0.0, 0.0}); }
  std::unique_ptr<Plant> linear_part() const override {
    plant::PmlmParameters lin = params_;
    lin.coulomb_friction_N = lin.viscous_friction_N_s_per_m = 0.0;
    lin.ripple_harmonics = 0;
    return std::make_unique<PmlmAxis>(lin, h_, substeps_, plant::PmlmState{});
  }

 private:
  plant::PmlmPlant model_;
  plant::PmlmParameters params_;
  double h_;
  int substeps_;
  plant::PmlmState initial_;
};

// Chapter 4's LPM (4.14). Its drive counts as limited when k_u u reaches the configured
// force limit (the model clips only when limit_output_force asks it to).
class LpmAxis final : public plant::Plant {
 public:
  LpmAxis(const plant::LpmParameters& p, double h, int substeps, plant::PmlmState initial, double force_limit_N)
      : model_(p, h, substeps), params_(p), h_(h), substeps_(substeps), initial_(initial), force_limit_N_(force_limit_N) {}
  std::unique_ptr<Plant> clone() const override { return std::make_unique<LpmAxis>(*this); }
  double output() const override { return model_.position_m(); }
  void step(double u) override {
    limited_ = std::abs(model_.drive_force_N(u)) >= force_limit_N_;  // before the step: the force it applies
    model_.step(u);
  }
  bool drive_limited() const override { return limited_; }
  void reset(plant::MeasurementNoise& e) override {
    model_.reset({e.measure(initial_.position_m), initial_.velocity_m_s});
  }
  bool motion(double& x, double& v) const override {
    x = model_.state().position_m;
    v = model_.state().velocity_m_s;
    return true;
  }
  void stop_at(double x) override { model_.reset({x, 0.0}); }
  std::unique_ptr<Plant> linear_part() const override {
    plant::LpmParameters lin = params_;
    lin.coulomb_friction_N = lin.viscous_friction_N_s_per_m = lin.ripple_amplitude_N = 0.0;
    return std::make_unique<LpmAxis>(lin, h_, substeps_, plant::PmlmState{}, force_limit_N_);
  }

 private:
  plant::LpmPlant model_;
  plant::LpmParameters params_;
  double h_;
  int substeps_;
  plant::PmlmState initial_;
  double force_limit_N_;
  bool limited_ = false;
};

// Chapters 5 and 6: an LTI plant with input delay; every state element gets its own
// initial-state error draw.
class LtiModel final : public plant::Plant {
 public:
  LtiModel(const config::LtiConfig& lti, double h) : model_(lti.model, h, options(lti)) {
    initial_ = Eigen::VectorXd::Zero(lti.model.A.rows());
    for (std::size_t i = 0; i < lti.initial_state.size(); ++i) {
      initial_[static_cast<Eigen::Index>(i)] = lti.initial_state[i];
    }
  }
  std::unique_ptr<Plant> clone() const override { return std::make_unique<LtiModel>(*this); }
  double output() const override { return model_.output(); }
  void step(double u) override { model_.step(u); }
  bool drive_limited() const override { return false; }
  void reset(plant::MeasurementNoise& e) override {
    Eigen::VectorXd x0 = initial_;
    for (Eigen::Index i = 0; i < x0.size(); ++i) x0[i] = e.measure(x0[i]);
    model_.reset(x0);
  }
  bool motion(double&, double&) const override { return false; }
  void stop_at(double) override {}
  std::unique_ptr<Plant> linear_part() const override { return nullptr; }

 private:
  static plant::LtiPlantOptions options(const config::LtiConfig& lti) {
    plant::LtiPlantOptions o;
    o.input_delay_s = lti.input_delay_s;
    return o;
  }
  plant::LtiPlant model_;
  Eigen::VectorXd initial_;
};

struct Entry {
  config::PlantType type;
  std::unique_ptr<plant::Plant> (*make)(const config::ExperimentConfig&);
};

// The registry: one line per plant type.
const Entry kPlants[] = {
    {config::PlantType::kPmlm,
     [](const config::ExperimentConfig& c) -> std::unique_ptr<plant::Plant> {
       return std::make_unique<PmlmAxis>(c.plant.pmlm, c.sample_time_s, c.plant.substeps, c.plant.initial_state);
     }},
    {config::PlantType::kLpm,
     [](const config::ExperimentConfig& c) -> std::unique_ptr<plant::Plant> {
       return std::make_unique<LpmAxis>(c.plant.lpm, c.sample_time_s, c.plant.substeps, c.plant.initial_state,
                                        c.plant.limits.force_N);
     }},
    {config::PlantType::kLti,
     [](const config::ExperimentConfig& c) -> std::unique_ptr<plant::Plant> {
       return std::make_unique<LtiModel>(c.plant.lti, c.sample_time_s);
     }},
    {config::PlantType::kTwoInertia,
     [](const config::ExperimentConfig& c) -> std::unique_ptr<plant::Plant> {
       return std::make_unique<plant::TwoInertiaPlant>(c.plant.two_inertia, c.sample_time_s,
                                                       c.plant.initial_state.position_m, c.plant.initial_state.velocity_m_s);
     }},
};

// Axes on their own: one model each.
class IndependentAxes final : public plant::MultiAxisPlant {
 public:
  explicit IndependentAxes(const config::ExperimentConfig& cfg) {
    for (int a = 0; a < cfg.axes(); ++a) axes_.push_back(make_plant(cfg.axis(a)));
  }
  IndependentAxes(const IndependentAxes& o) {
    for (const auto& a : o.axes_) axes_.push_back(a->clone());
  }
  std::unique_ptr<MultiAxisPlant> clone() const override { return std::make_unique<IndependentAxes>(*this); }
  int axes() const override { return static_cast<int>(axes_.size()); }
  double output(int a) const override { return at(a).output(); }
  void step(const double* u) override {
    for (std::size_t a = 0; a < axes_.size(); ++a) axes_[a]->step(u[a]);
  }
  bool drive_limited(int a) const override { return at(a).drive_limited(); }
  void reset(int a, plant::MeasurementNoise& e) override { at(a).reset(e); }
  bool motion(int a, double& x, double& v) const override { return at(a).motion(x, v); }
  void stop_at(int a, double x) override { at(a).stop_at(x); }
  std::unique_ptr<MultiAxisPlant> linear_part() const override {
    auto out = std::unique_ptr<IndependentAxes>(new IndependentAxes());
    for (const auto& a : axes_) {
      out->axes_.push_back(a->linear_part());
      if (!out->axes_.back()) return nullptr;
    }
    return out;
  }

 private:
  IndependentAxes() = default;
  plant::Plant& at(int a) const { return *axes_[static_cast<std::size_t>(a)]; }
  std::vector<std::unique_ptr<plant::Plant>> axes_;
};

// The H-gantry: the two axes' motors (each axis' plant section) under one beam.
class GantryModel final : public plant::MultiAxisPlant {
 public:
  explicit GantryModel(const config::ExperimentConfig& cfg)
      : GantryModel(cfg.axis(0).plant.pmlm, cfg.axis(1).plant.pmlm, cfg.gantry.beam, cfg.sample_time_s,
                    cfg.plant.substeps, {cfg.axis(0).plant.initial_state, cfg.axis(1).plant.initial_state}) {}
  GantryModel(const plant::PmlmParameters& a, const plant::PmlmParameters& b, const plant::GantryParameters& g,
              double h, int substeps, std::array<plant::PmlmState, 2> initial)
      : model_({a, b}, g, h, substeps), initial_(initial), h_(h), substeps_(substeps) {}
  std::unique_ptr<MultiAxisPlant> clone() const override { return std::make_unique<GantryModel>(*this); }
  int axes() const override { return plant::GantryPlant::kAxes; }
  double output(int a) const override { return model_.position_m(a); }
  void step(const double* u) override { model_.step({u[0], u[1]}); }
  bool drive_limited(int a) const override { return model_.force_limited(a); }
  void reset(int a, plant::MeasurementNoise& e) override {
    const auto& x0 = initial_[static_cast<std::size_t>(a)];
    set(a, {e.measure(x0.position_m), x0.velocity_m_s, 0.0});
  }
  bool motion(int a, double& x, double& v) const override {
    x = model_.state(a).position_m;
    v = model_.state(a).velocity_m_s;
    return true;
  }
  void stop_at(int a, double x) override { set(a, {x, 0.0, 0.0}); }
  std::unique_ptr<MultiAxisPlant> linear_part() const override {
    auto lin = [&](int a) {
      plant::PmlmParameters p = model_.axis_parameters(a);
      p.coulomb_friction_N = p.viscous_friction_N_s_per_m = 0.0;
      p.ripple_harmonics = 0;
      return p;
    };
    return std::make_unique<GantryModel>(lin(0), lin(1), model_.parameters(), h_, substeps_,
                                         std::array<plant::PmlmState, 2>{});
  }

 private:
  void set(int a, const plant::PmlmState& s) {
    plant::GantryPlant::State x{model_.state(0), model_.state(1)};
    x[static_cast<std::size_t>(a)] = s;
    model_.reset(x);
  }
  plant::GantryPlant model_;
  std::array<plant::PmlmState, 2> initial_;
  double h_;
  int substeps_;
};

}  // namespace

std::unique_ptr<plant::MultiAxisPlant> make_axes_plant(const config::ExperimentConfig& cfg) {
  if (cfg.gantry.enabled) return std::make_unique<GantryModel>(cfg);
  return std::make_unique<IndependentAxes>(cfg);
}

std::unique_ptr<plant::Plant> make_plant(const config::ExperimentConfig& cfg) {
  if (cfg.plant.external && !cfg.plant.has_model) {
    throw std::invalid_argument("plant.type external without plant.model: there is no model of the plant");
  }
  for (const auto& e : kPlants) {
    if (e.type == cfg.plant.type) return e.make(cfg);
  }
  throw std::invalid_argument("no plant model registered for this plant.type");
}

}  // namespace iterum::plants
