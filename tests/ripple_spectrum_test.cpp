#include "learning/ripple_spectrum.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace iterum::learning;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(ResampleOnPosition, LinearInterpolationOnAUniformGrid) {
  Eigen::VectorXd x(4), v(4);
  x << 0.0, 0.1, 0.3, 0.4;
  v << 0.0, 1.0, 3.0, 4.0;  // v = 10 x
  const Eigen::VectorXd r = resample_on_position(x, v, 0.05);
  ASSERT_EQ(r.size(), 9);
  for (Eigen::Index i = 0; i < r.size(); ++i) EXPECT_NEAR(r[i], 0.5 * static_cast<double>(i), 1e-12);
  Eigen::VectorXd back(4);
  back << 0.0, 0.2, 0.1, 0.4;
  EXPECT_THROW(resample_on_position(back, v, 0.05), std::invalid_argument);
}

TEST(RippleSpectrum, FindsTheThesisRippleAndItsHarmonic) {
  // (2.30): 8 sin(2 pi 0.0143 x) + 0.4 sin(2 pi 0.0286 x), x in mm, over 700 mm.
  const double dx_m = 1e-4;
  const auto n = static_cast<Eigen::Index>(0.7 / dx_m);
  Eigen::VectorXd u(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x_mm = 1e3 * dx_m * static_cast<double>(i);
    u[i] = 3.0 + 8 * std::sin(2 * kPi * 0.0143 * x_mm) + 0.4 * std::sin(2 * kPi * 0.0286 * x_mm);
  }
  const RippleSpectrumAnalyzer fft(static_cast<std::size_t>(n), dx_m, 8);
  const Spectrum s = fft.analyze(u, 3, 0.02);
  ASSERT_GE(s.peaks.size(), 2u);
  EXPECT_NEAR(s.peaks[0].frequency_per_m * 1e-3, 0.0143, 0.00005);  // per mm
  EXPECT_NEAR(s.peaks[0].amplitude, 8.0, 0.2);
  EXPECT_NEAR(s.peaks[1].frequency_per_m * 1e-3, 0.0286, 0.0001);
  EXPECT_NEAR(s.peaks[1].amplitude, 0.4, 0.05);
  EXPECT_THROW(fft.analyze(Eigen::VectorXd::Zero(5), 3), std::invalid_argument);
}

// Section 2.3 end to end through the role objects: the 1 mm/s jog of the shipped config.
#include "core/config.hpp"
#include "core/roles.hpp"
#include "supervisor/identification.hpp"
#include "test_util.hpp"

TEST(RippleIdentification, ShippedConfigFindsPointZeroOneFourThreePerMm) {
  using namespace iterum;
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch2_identify_ripple.yaml");
  roles::PlantRole plant(cfg);
  roles::ControllerRole ctl(cfg);
  plant.begin_trial(1);
  ctl.begin_trial(1, roles::LearningUpdate{});
  for (int k = 0; k < ctl.samples_per_trial(); ++k) {
    const double u = ctl.step(k, plant.measure_m());
    if (k + 1 < ctl.samples_per_trial()) plant.apply(u);
  }
  const auto s = supervisor::identify_ripple(cfg.identification, cfg.sample_time_s, ctl.record());
  ASSERT_FALSE(s.peaks.empty());
  EXPECT_NEAR(s.peaks[0].frequency_per_m * 1e-3, 0.0143, 0.0002);
  // 8 N of ripple is 8 / (K_f / R) = 1.034 V of control signal.
  EXPECT_NEAR(s.peaks[0].amplitude, 8.0 / (130.0 / 16.8), 0.05);
  EXPECT_LT(s.peaks.size() > 1 ? s.peaks[1].amplitude : 0.0, 0.1 * s.peaks[0].amplitude);
}
