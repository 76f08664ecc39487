// The model-inverse learning filter (learning/model_inverse_filter.hpp): the exact inverse of
// a minimum-phase model learns the whole window in one trial; Tomizuka's ZPETC of a
// non-minimum-phase model has zero phase and the gain |B_u|^2 / B_u(1)^2.
#include "learning/model_inverse_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "learning/filtered_ilc.hpp"
#include "plant/lti_plant.hpp"

using namespace iterum;
using learning::ModelInverseFilter;

namespace {
struct Discrete {
  plant::StateSpace d;
  Eigen::VectorXd g;
  int r = 0;
};

Discrete sampled(const plant::TransferFunction& tf, double h, int n) {
  const plant::LtiPlant p(tf, h);
  Discrete out;
  out.d = p.delay_free_realisation();
  out.g.resize(n);
  p.markov_parameters(out.g);
  while (out.g[out.r] == 0.0) ++out.r;
  return out;
}

Eigen::VectorXd simulate(const plant::TransferFunction& tf, double h, const Eigen::VectorXd& u) {
  plant::LtiPlant p(tf, h);
  Eigen::VectorXd y(u.size());
  for (Eigen::Index k = 0; k < u.size(); ++k) {
    y[k] = p.output();
    p.step(u[k]);
  }
  return y;
}

std::complex<double> symbol(const Eigen::VectorXd& g, double w, double h) {
  std::complex<double> s = 0.0;
  for (Eigen::Index j = 0; j < g.size(); ++j) s += g[j] * std::polar(1.0, -w * h * static_cast<double>(j));
  return s;
}
}  // namespace

TEST(ModelInverseFilter, MinimumPhaseInverseLearnsTheWindowInOneTrial) {
  const plant::TransferFunction tf{{10.0, 20.0}, {1.0, 4.0, 3.0}};  // 10 (s + 2) / ((s + 1)(s + 3))
  const double h = 0.01;
  const int n = 400;
  const Discrete m = sampled(tf, h, n);
  const ModelInverseFilter inverse(m.d.A, m.d.B, m.d.C, m.r);
  ASSERT_TRUE(inverse.minimum_phase());
  learning::FilteredIlc ilc(inverse, 1.0, {}, h);  // Q none, gain 1
  Eigen::VectorXd yd(n), u0 = Eigen::VectorXd::Zero(n), u1(n);
  for (int k = 0; k < n; ++k) yd[k] = std::sin(0.02 * k) + 0.5 * std::sin(0.13 * k);
  const Eigen::VectorXd e0 = yd - simulate(tf, h, u0);
  ASSERT_EQ(ilc.update(u0, e0, u1), learning::UpdateStatus::kOk);
  const Eigen::VectorXd e1 = yd - simulate(tf, h, u1);
  EXPECT_LT(e1.tail(n - m.r).cwiseAbs().maxCoeff(), 1e-9 * yd.cwiseAbs().maxCoeff());  // L G = I on the window
  EXPECT_GT(e0.tail(n - m.r).cwiseAbs().maxCoeff(), 0.5);
}

TEST(ModelInverseFilter, ZpetcHasZeroPhaseAndTomizukasGain) {
  // Relative degree 3 sampled fast: a sampling zero near -3.7, outside the unit circle.
  const plant::TransferFunction tf{{1000.0}, {1.0, 30.0, 300.0, 1000.0}};  // 1000 / (s + 10)^3
  const double h = 0.01;
  const Discrete m = sampled(tf, h, 3000);
  const ModelInverseFilter zpetc(m.d.A, m.d.B, m.d.C, m.r);
  ASSERT_EQ(zpetc.unstable_zeros(), 1);
  EXPECT_GT(zpetc.bu()[1], 3.0);  // 1 - z_u z^-1 with z_u about -3.7
  for (double w = 0.5; w < 3.14159 / h; w *= 1.3) {
    const std::complex<double> lg = zpetc.response(w, h) * symbol(m.g, w, h);
    std::complex<double> bu = 0.0;
    for (std::size_t j = 0; j < zpetc.bu().size(); ++j) bu += zpetc.bu()[j] * std::polar(1.0, -w * h * static_cast<double>(j));
    const double expected = std::norm(bu) / (zpetc.bu_at_one() * zpetc.bu_at_one());
    EXPECT_NEAR(lg.imag(), 0.0, 1e-8) << "w = " << w;  // zero phase
    EXPECT_NEAR(lg.real(), expected, 1e-8 * std::max(1.0, expected)) << "w = " << w;
  }
  EXPECT_NEAR((zpetc.response(1e-6, h) * symbol(m.g, 1e-6, h)).real(), 1.0, 1e-6);  // unity at DC
}

TEST(ModelInverseFilter, ZpetcOverATrialIsTheZeroPhaseFirInside) {
  // L (G u) = B_u(z) B_u(z^-1) u / B_u(1)^2 away from the trial's ends: at the end e is
  // clamped; at the start B_u(z) would need the output before t = 0 (1 / B_s from rest then
  // starts off by a transient that dies with the stable zeros, here -0.27 per sample).
  const plant::TransferFunction tf{{1000.0}, {1.0, 30.0, 300.0, 1000.0}};
  const double h = 0.01;
  const int n = 300;
  const Discrete m = sampled(tf, h, n);
  ModelInverseFilter zpetc(m.d.A, m.d.B, m.d.C, m.r);
  Eigen::VectorXd u(n);
  for (int k = 0; k < n; ++k) u[k] = std::cos(0.07 * k) * std::exp(-0.004 * k) + (k > 50 ? 0.3 : 0.0);
  const Eigen::VectorXd y = simulate(tf, h, u);
  Eigen::VectorXd le(n);
  zpetc.apply(y, le);
  const auto& bu = zpetc.bu();
  const int mu = static_cast<int>(bu.size()) - 1;
  const double scale = 1.0 / (zpetc.bu_at_one() * zpetc.bu_at_one());
  EXPECT_GT(std::abs(le[0] - scale * u[0] * (bu[0] * bu[0] + bu[1] * bu[1])), 1e-3);  // the start's transient
  for (int k = 30; k + m.r + mu < n; ++k) {
    double fir = 0.0;
    for (int i = 0; i <= mu; ++i) {
      for (int j = 0; j <= mu; ++j) {
        const int at = k + j - i;
        if (at >= 0) fir += bu[static_cast<std::size_t>(i)] * bu[static_cast<std::size_t>(j)] * u[at];
      }
    }
    ASSERT_NEAR(le[k], scale * fir, 1e-9) << "k = " << k;
  }
}

TEST(ModelInverseFilter, RefusesWhatCannotBeInverted) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(2, 2) * 0.5;
  Eigen::VectorXd b = Eigen::VectorXd::Ones(2);
  Eigen::RowVectorXd c(2);
  c << 1.0, -1.0;  // C B = 0, C A B = 0: no first Markov parameter at r = 1
  EXPECT_THROW(ModelInverseFilter(a, b, c, 1), std::invalid_argument);
  EXPECT_THROW(ModelInverseFilter(a, b, c, 0), std::invalid_argument);
}
