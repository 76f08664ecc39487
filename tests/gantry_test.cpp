// The H-gantry through the whole stack: its config, the plant role on the coupled model, the
// cross-coupled law, the synchronisation error reported, and the coupled convergence check.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/config.hpp"
#include "core/roles.hpp"
#include "learning/cross_coupled_ilc.hpp"
#include "learning/filtered_ilc.hpp"
#include "plant/gantry_plant.hpp"
#include "supervisor/convergence.hpp"
#include "supervisor/experiment.hpp"
#include "supervisor/inprocess.hpp"
#include "supervisor/learning_law.hpp"
#include "test_util.hpp"

using namespace iterum;

namespace {
std::string cross() { return test::source_dir() + "/configs/gantry_cross_coupled_ilc.yaml"; }
std::string independent() { return test::source_dir() + "/configs/gantry_independent_ilc.yaml"; }
std::string gantry_error(const std::string& yaml, const config::Overrides& o = {}) {
  return test::config_error_of(test::scratch_dir("gantry"), yaml, o);
}


}  // namespace

TEST(Gantry, ConfigCouplesTwoPmlmAxes) {
  const auto cfg = config::load_config(cross());
  ASSERT_EQ(cfg.axes(), 2);
  EXPECT_TRUE(cfg.gantry.enabled);
  EXPECT_TRUE(cfg.synchronised());
  EXPECT_DOUBLE_EQ(cfg.gantry.beam.beam_inertia_kg_m2, 4.0 * 0.36 / 12);  // uniform beam by default
  EXPECT_EQ(cfg.axis(1).plant.pmlm.ripple[0].phase_rad, 2.0);
  EXPECT_EQ(cfg.axis(0).plant.pmlm.ripple[0].phase_rad, 0.0);
  EXPECT_TRUE(cfg.learning.cross_coupling.enabled);
  EXPECT_EQ(cfg.learning.cross_coupling.q_order, 2);
  EXPECT_FALSE(config::load_config(independent()).learning.cross_coupling.enabled);

  const std::string base = test::read_text(cross());
  const std::string one_axis = base.substr(0, base.find("axes:\n"));
  EXPECT_NE(gantry_error(one_axis).find("gantry: couples two axes"), std::string::npos) << gantry_error(one_axis);
  std::string e = gantry_error(base, config::parse_overrides({"gantry.load_position_m=0.4"}));
  EXPECT_NE(e.find("gantry.load_position_m"), std::string::npos) << e;
  e = gantry_error(test::replaced_once(base, "  - name: y2\n", "  - name: y2\n    learning: {cross_coupling: {gamma_p: 0.3}}\n"));
  EXPECT_NE(e.find("axes[1].learning.cross_coupling: the coupling is the pair's"), std::string::npos) << e;
  e = gantry_error(base, config::parse_overrides({"dds.plant_nodes=sideways"}));
  EXPECT_NE(e.find("dds.plant_nodes"), std::string::npos) << e;
  e = gantry_error(test::read_text(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml"), config::parse_overrides({"dds.plant_nodes=per_axis"}));
  EXPECT_NE(e.find("dds.plant_nodes: per_axis needs several axes"), std::string::npos) << e;
  e = gantry_error(test::replaced_once(base, "  - name: y2\n    plant:\n", "  - name: y2\n    plant:\n      substeps: 4\n"));
  EXPECT_NE(e.find("the same substeps"), std::string::npos) << e;
}

// The plant role steps the coupled model: what it measures is GantryPlant's, bit for bit.
TEST(Gantry, PlantRoleIsTheGantryModel) {
  const auto cfg = config::load_config(cross());
  roles::PlantRole role(cfg);
  plant::GantryPlant model({cfg.axis(0).plant.pmlm, cfg.axis(1).plant.pmlm}, cfg.gantry.beam, cfg.sample_time_s,
                           cfg.plant.substeps);
  role.begin_trial(1);
  double y[2], applied[2];
  for (int k = 0; k < 2000; ++k) {
    role.measure(y);
    ASSERT_EQ(y[0], model.position_m(0));
    ASSERT_EQ(y[1], model.position_m(1));
    const double u[2] = {30.0 * std::sin(0.002 * k), 30.0 * std::sin(0.002 * k)};
    role.apply(u, applied);
    model.step({u[0], u[1]});
  }
  EXPECT_NE(y[0], y[1]);  // the same input, the beam's load and the ripples skew it
  // A snapshot is a copy of the coupled state.
  roles::PlantRole copy(role);
  copy.measure(y);
  EXPECT_EQ(y[0], model.position_m(0));
}

// The cross-coupled law: each axis' filtered ILC, then the skew's correction + on y1, - on y2.
TEST(Gantry, CrossCoupledLawIsEachAxisLawPlusTheCoupling) {
  const auto cfg = config::load_config(cross(), config::parse_overrides({"experiment.trials=1"}));
  supervisor::Experiment run(cfg, "", nullptr);
  ASSERT_EQ(supervisor::run_trials(cfg, run), 1);
  const auto law = supervisor::make_learning_law(cfg);
  ASSERT_TRUE(law);
  // One trial's record, from the controller and plant roles.
  roles::PlantRole plant(cfg);
  roles::ControllerRole ctl(cfg);
  const int n = ctl.samples_per_trial();
  const auto& d = test::run_one_trial(plant, ctl);
  roles::LearningUpdate next;
  next.apply_to_trial = 2;
  next.based_on_trial = 1;
  const Eigen::VectorXd zeros = Eigen::VectorXd::Zero(d.samples());
  std::string why;
  ASSERT_EQ(law->update({d, zeros}, next, &why), supervisor::LearningLaw::Outcome::kLearned) << why;
  const auto& f = cfg.learning.filtered;
  const auto& x = cfg.learning.cross_coupling;
  const Eigen::VectorXd e = d.error_m();
  Eigen::VectorXd u1(n), u2(n);
  learning::FilteredIlc l1({f.gamma_p, f.gamma_d, f.lead}, {f.q_order, f.q_cutoff_hz}, cfg.sample_time_s);
  learning::FilteredIlc l2 = l1;
  ASSERT_EQ(l1.update(d.reference_offset_m.head(n), e.head(n), u1), learning::UpdateStatus::kOk);
  ASSERT_EQ(l2.update(d.reference_offset_m.tail(n), e.tail(n), u2), learning::UpdateStatus::kOk);
  learning::CrossCoupling c({x.gamma_p, 0.0, x.lead}, {x.q_order, x.q_cutoff_hz}, cfg.sample_time_s);
  ASSERT_EQ(c.update(e.head(n), e.tail(n), u1, u2), learning::UpdateStatus::kOk);
  ASSERT_EQ(next.reference_offset_m.size(), 2 * n);
  EXPECT_EQ(next.reference_offset_m.head(n), u1);
  EXPECT_EQ(next.reference_offset_m.tail(n), u2);
  // trials.csv's synchronisation columns are e1 - e2's figures.
  ASSERT_TRUE(run.trials().front().sync_metrics.has_value());
  const Eigen::VectorXd skew_um = (e.head(n) - e.tail(n)) * 1e6;
  EXPECT_DOUBLE_EQ(run.trials().front().sync_metrics->e_max, skew_um.cwiseAbs().maxCoeff());
}

// Without a beam and without coupling the MIMO condition is the two axes' own: at every
// frequency sigma_max of a diagonal symbol is the larger axis' factor.
TEST(Gantry, CoupledCheckOfDecoupledAxesIsTheWorstAxis) {
  const auto cfg = config::load_config(
      independent(), config::parse_overrides({"gantry.beam_mass_kg=0", "gantry.load_mass_kg=0",
                                              "gantry.yaw_stiffness_N_m_per_rad=0", "gantry.yaw_damping_N_m_s_per_rad=0",
                                              "gantry.beam_inertia_kg_m2=0"}));
  const auto coupled = supervisor::check_convergence(cfg);
  ASSERT_TRUE(coupled.applies);
  config::ExperimentConfig alone = cfg.axis(1);
  alone.axis_configs.clear();
  alone.gantry.enabled = false;
  const auto y2 = supervisor::check_convergence(alone);
  alone = cfg.axis(0);
  alone.axis_configs.clear();
  alone.gantry.enabled = false;
  const auto y1 = supervisor::check_convergence(alone);
  ASSERT_EQ(coupled.curve.size(), y1.curve.size());
  for (std::size_t i = 0; i < coupled.curve.size(); i += 37) {
    EXPECT_NEAR(coupled.curve[i].factor, std::max(y1.curve[i].factor, y2.curve[i].factor), 1e-9) << i;
  }
  EXPECT_EQ(coupled.verdict, y1.verdict);
}

// The shipped gantry: the coupled check applies and says what the run then does.
TEST(Gantry, CoupledCheckOfTheShippedGantry) {
  for (const auto& path : {cross(), independent()}) {
    const auto cfg = config::load_config(path);
    const auto r = supervisor::check_convergence(cfg);
    ASSERT_TRUE(r.applies) << path;
    EXPECT_TRUE(r.converges) << path;
    EXPECT_FALSE(r.curve.empty());
    bool cross_response = false;
    for (const auto& f : r.figures) cross_response = cross_response || (f.name.find("cross responses") != std::string::npos && f.value > 0.01);
    EXPECT_TRUE(cross_response) << "the beam couples the axes";
  }
}
