// The Plant interface and its registry (core/plants.hpp): each model through the interface
// steps exactly as the model itself, clones carry the whole state, the linear part drops
// the nonlinear terms, and the plant role's snapshot is a copy.
#include "core/plants.hpp"

#include <gtest/gtest.h>

#include "core/roles.hpp"
#include "plant/lpm_plant.hpp"
#include "plant/lti_plant.hpp"
#include "plant/pmlm_plant.hpp"
#include "plant/two_inertia_plant.hpp"
#include "test_util.hpp"

using namespace iterum;

namespace {
config::ExperimentConfig shipped(const std::string& name) {
  return config::load_config(test::source_dir() + "/configs/" + name + ".yaml");
}
plant::MeasurementNoise no_error() { return plant::MeasurementNoise(plant::MeasurementNoiseParameters{}); }
}  // namespace

TEST(Plants, PmlmThroughTheInterfaceStepsAsTheModel) {
  const auto cfg = shipped("ch3_ilc_pmlm");
  auto p = plants::make_plant(cfg);
  auto e = no_error();
  p->reset(e);
  plant::PmlmPlant direct(cfg.plant.pmlm, cfg.sample_time_s, cfg.plant.substeps);
  direct.reset({cfg.plant.initial_state.position_m, cfg.plant.initial_state.velocity_m_s, 0.0});
  for (int k = 0; k < 200; ++k) {
    const double u = 20.0 * std::sin(0.05 * k);
    p->step(u);
    direct.step(u);
    ASSERT_EQ(p->output(), direct.position_m());  // bit for bit
    ASSERT_EQ(p->drive_limited(), direct.force_limited());
  }
  double x = 0, v = 0;
  ASSERT_TRUE(p->motion(x, v));
  EXPECT_EQ(x, direct.state().position_m);
  EXPECT_EQ(v, direct.state().velocity_m_s);
  p->stop_at(0.25);
  ASSERT_TRUE(p->motion(x, v));
  EXPECT_EQ(x, 0.25);
  EXPECT_EQ(v, 0.0);
}

TEST(Plants, LpmCountsItsDriveLimitAtTheConfiguredForce) {
  auto cfg = shipped("ch4_pid_tune_lpm");
  cfg.plant.limits.force_N = 40.0;
  auto p = plants::make_plant(cfg);
  p->step(1.0);  // 8.1 N
  EXPECT_FALSE(p->drive_limited());
  p->step(40.0 / cfg.plant.lpm.force_gain_N_per_V);  // exactly at the limit counts
  EXPECT_TRUE(p->drive_limited());
}

TEST(Plants, LtiThroughTheInterfaceHasNoTravelAndNoSeparateLinearPart) {
  const auto cfg = shipped("ch5_rc_delay");
  auto p = plants::make_plant(cfg);
  plant::LtiPlantOptions o;
  o.input_delay_s = cfg.plant.lti.input_delay_s;
  plant::LtiPlant direct(cfg.plant.lti.model, cfg.sample_time_s, o);
  for (int k = 0; k < 100; ++k) {
    p->step(std::cos(0.1 * k));
    direct.step(std::cos(0.1 * k));
    ASSERT_EQ(p->output(), direct.output());
  }
  double x = 0, v = 0;
  EXPECT_FALSE(p->motion(x, v));
  EXPECT_FALSE(p->drive_limited());
  EXPECT_EQ(p->linear_part(), nullptr);
}

TEST(Plants, TheLinearPartLeavesOutFrictionAndRippleAndStartsAtRest) {
  const auto cfg = shipped("ch3_ilc_pmlm");  // 10 N Coulomb friction, 8.5 N ripple
  auto lin = plants::make_plant(cfg)->linear_part();
  ASSERT_NE(lin, nullptr);
  plant::PmlmParameters bare = cfg.plant.pmlm;
  bare.coulomb_friction_N = bare.viscous_friction_N_s_per_m = 0.0;
  bare.ripple_harmonics = 0;
  plant::PmlmPlant direct(bare, cfg.sample_time_s, cfg.plant.substeps);
  EXPECT_EQ(lin->output(), 0.0);
  for (int k = 0; k < 100; ++k) {
    lin->step(1.0);
    direct.step(1.0);
    ASSERT_EQ(lin->output(), direct.position_m());
  }
  EXPECT_GT(lin->output(), 0.0);  // 1 V moves the frictionless axis
}

TEST(Plants, ACloneCarriesTheWholeStateAndThenGoesItsOwnWay) {
  auto p = plants::make_plant(shipped("ch5_rc_delay"));  // with an input delay: the FIFO is state too
  for (int k = 0; k < 300; ++k) p->step(std::sin(0.05 * k));
  ASSERT_NE(p->output(), 0.0);  // the input has come through the delay
  auto q = p->clone();
  for (int k = 0; k < 300; ++k) {
    p->step(0.5);
    q->step(0.5);
    ASSERT_EQ(p->output(), q->output());
  }
  for (int k = 0; k < 300; ++k) {
    q->step(100.0);
    p->step(0.0);
  }
  EXPECT_NE(p->output(), q->output());
}

TEST(Plants, PlantRoleCopyIsASnapshot) {
  roles::PlantRole a(shipped("ch3_ilc_pmlm"));
  for (int k = 0; k < 50; ++k) a.apply(30.0);
  roles::PlantRole b(a);
  const double at = a.measure_m();
  EXPECT_EQ(b.measure_m(), at);
  for (int k = 0; k < 50; ++k) b.apply(-30.0);
  EXPECT_EQ(a.measure_m(), at);  // the original did not move
  EXPECT_NE(b.measure_m(), at);
  a = b;
  EXPECT_EQ(a.measure_m(), b.measure_m());
}

TEST(Plants, EveryPlantTypeHasARegistryEntry) {
  for (const char* name : {"ch3_ilc_pmlm", "ch4_pid_tune_lpm", "ch5_rc_delay", "flex_filtered_ilc"}) {
    EXPECT_NE(plants::make_plant(shipped(name)), nullptr) << name;
  }
}

TEST(Plants, TwoInertiaThroughTheInterfaceStepsAsTheModelWithItsForceLimit) {
  const auto cfg = shipped("flex_filtered_ilc");
  auto p = plants::make_plant(cfg);
  auto e = no_error();
  p->reset(e);
  plant::TwoInertiaPlant direct(cfg.plant.two_inertia, cfg.sample_time_s);
  EXPECT_EQ(cfg.plant.two_inertia.max_force_N, cfg.plant.limits.force_N);  // limits.force_N is the drive's
  for (int k = 0; k < 200; ++k) {
    const double u = 12.0 * std::sin(0.05 * k);  // beyond 500 N / 50 N/V = 10 V at the peaks
    p->step(u);
    direct.step(u);
    ASSERT_EQ(p->output(), direct.output());
    ASSERT_EQ(p->drive_limited(), std::abs(u) >= 10.0);
  }
  auto lin = p->linear_part();  // itself, at rest, without the limit
  ASSERT_NE(lin, nullptr);
  EXPECT_EQ(lin->output(), 0.0);
  lin->step(20.0);
  EXPECT_FALSE(lin->drive_limited());
}
