#include "plant/lti_plant.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <vector>

using iterum::plant::LtiPlant;
using iterum::plant::LtiPlantOptions;
using iterum::plant::StateSpace;
using iterum::plant::TransferFunction;
using iterum::plant::to_state_space;

namespace {
const TransferFunction kFirstOrder{{1.0}, {1.0, 1.0}};             // 1/(s+1)
const TransferFunction kSection5_4{{25.0}, {1.0, 10.0, 25.0}};     // 25/(s+5)², (5.40) without the delay

LtiPlantOptions with_delay(double delay_s) {
  LtiPlantOptions o;
  o.input_delay_s = delay_s;
  return o;
}

std::vector<double> step_response(LtiPlant& p, int samples) {  // y_0 .. y_{samples-1}
  std::vector<double> y;
  p.reset();
  for (int k = 0; k < samples; ++k) {
    y.push_back(p.output());
    p.step(1.0);
  }
  return y;
}
}  // namespace

TEST(LtiPlant, FirstOrderZeroOrderHoldByHand) {
  const double h = 0.1;
  LtiPlant p(kFirstOrder, h);
  ASSERT_EQ(p.order(), 1);
  EXPECT_NEAR(p.Ad()(0, 0), std::exp(-h), 1e-15);       // F = e^{Ah}, (5.2)
  EXPECT_NEAR(p.Bd()(0), 1.0 - std::exp(-h), 1e-15);    // G = ∫₀ʰ e^{Aσ} dσ B
  EXPECT_DOUBLE_EQ(p.Cd()(0), 1.0);
  EXPECT_DOUBLE_EQ(p.Dd(), 0.0);
  EXPECT_EQ(p.delay_samples(), 0);
  EXPECT_TRUE(p.delay_is_whole_samples());
  // A held unit step is exactly a step: y_k = 1 - e^{-kh}, with y_0 measured before u_0.
  const std::vector<double> y = step_response(p, 50);
  for (int k = 0; k < 50; ++k) EXPECT_NEAR(y[static_cast<std::size_t>(k)], 1.0 - std::exp(-k * h), 1e-14) << k;
}

TEST(LtiPlant, SecondOrderStepResponseIsExactAtTheSamples) {
  // 25/(s+5)²: y(t) = 1 - e^{-5t}(1 + 5t) for a unit step.
  const double h = 0.01;
  LtiPlant p(kSection5_4, h);
  const std::vector<double> y = step_response(p, 300);
  for (int k = 0; k < 300; ++k) {
    const double t = k * h;
    EXPECT_NEAR(y[static_cast<std::size_t>(k)], 1.0 - std::exp(-5 * t) * (1 + 5 * t), 1e-13) << k;
  }
}

TEST(LtiPlant, TransferFunctionAndStateSpaceOfOneSystemAgree) {
  // 25/(s+5)² as two cascaded 5/(s+5) lags: a different realisation from the canonical one.
  StateSpace cascade;
  cascade.A.resize(2, 2);
  cascade.A << -5, 0, 5, -5;
  cascade.B.resize(2);
  cascade.B << 5, 0;
  cascade.C.resize(2);
  cascade.C << 0, 1;
  LtiPlant from_tf(kSection5_4, 0.02, with_delay(0.06)), from_ss(cascade, 0.02, with_delay(0.06));
  for (int k = 0; k < 400; ++k) {
    const double u = std::sin(0.05 * k) + (k % 37 == 0 ? 1.0 : 0.0);
    ASSERT_NEAR(from_tf.output(), from_ss.output(), 1e-12) << k;
    from_tf.step(u);
    from_ss.step(u);
  }
  Eigen::VectorXd g_tf(40), g_ss(40);
  from_tf.markov_parameters(g_tf);
  from_ss.markov_parameters(g_ss);
  EXPECT_LT((g_tf - g_ss).cwiseAbs().maxCoeff(), 1e-14);
  // Controllable canonical form of the transfer function, by hand.
  const StateSpace ss = to_state_space(kSection5_4);
  EXPECT_DOUBLE_EQ(ss.A(0, 0), -10.0);
  EXPECT_DOUBLE_EQ(ss.A(0, 1), -25.0);
  EXPECT_DOUBLE_EQ(ss.A(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(ss.C(1), 25.0);
  EXPECT_DOUBLE_EQ(ss.D, 0.0);
}

TEST(LtiPlant, BiproperPlantReadsTheInputHeldOverTheLastInterval) {
  // (s+2)/(2s+2) = 0.5 + 0.5/(s+1): D = 0.5. y_k = C x_k + D u_{k-1} (left limit at t_k).
  const StateSpace ss = to_state_space({{1.0, 2.0}, {2.0, 2.0}});
  EXPECT_DOUBLE_EQ(ss.A(0, 0), -1.0);
  EXPECT_DOUBLE_EQ(ss.C(0), 0.5);
  EXPECT_DOUBLE_EQ(ss.D, 0.5);
  const double h = 0.1;
  LtiPlant p(ss, h);
  EXPECT_DOUBLE_EQ(p.output(), 0.0);  // at rest: nothing applied before t_0
  p.step(1.0);
  EXPECT_NEAR(p.output(), 0.5 + 0.5 * (1 - std::exp(-h)), 1e-15);
  p.step(0.0);  // u_1 = 0: y_2 = C x_2 + D u_1
  EXPECT_NEAR(p.output(), 0.5 * (1 - std::exp(-h)) * std::exp(-h), 1e-15);
  Eigen::VectorXd g(3);
  p.markov_parameters(g);
  EXPECT_DOUBLE_EQ(g[0], 0.0);
  EXPECT_NEAR(g[1], 0.5 + 0.5 * (1 - std::exp(-h)), 1e-15);
}

TEST(LtiPlant, WholeSampleDelayShiftsTheStepResponseByExactlyThoseSamples) {
  const double h = 0.05;
  LtiPlant plain(kFirstOrder, h), delayed(kFirstOrder, h, with_delay(2 * h));
  EXPECT_EQ(delayed.delay_samples(), 2);
  EXPECT_TRUE(delayed.delay_is_whole_samples());
  EXPECT_EQ(delayed.Bd_fraction().squaredNorm(), 0.0);
  const std::vector<double> y = step_response(plain, 60), yd = step_response(delayed, 60);
  EXPECT_EQ(yd[0], 0.0);
  EXPECT_EQ(yd[1], 0.0);
  EXPECT_EQ(yd[2], 0.0);
  for (std::size_t k = 2; k < 60; ++k) EXPECT_EQ(yd[k], y[k - 2]) << k;  // same arithmetic, bit for bit
  // The delay of section 5.4.3 is 280 samples at 10 ms, although 2.8 / 0.01 < 280 in binary.
  EXPECT_EQ(LtiPlant(kFirstOrder, 0.01, with_delay(2.8)).delay_samples(), 280);
  EXPECT_TRUE(LtiPlant(kFirstOrder, 0.01, with_delay(2.8)).delay_is_whole_samples());
}

TEST(LtiPlant, FractionalDelayIsTheExactSplitHold) {
  // L = 2.5 samples: y(t) = 1 - e^{-(t - L)} for t >= L, exactly, at every sample.
  const double h = 0.1, delay = 0.25;
  LtiPlant p(kFirstOrder, h, with_delay(delay));
  EXPECT_EQ(p.delay_samples(), 2);
  EXPECT_NEAR(p.fractional_delay_s(), 0.05, 1e-15);
  EXPECT_FALSE(p.delay_is_whole_samples());
  EXPECT_NEAR(p.Bd()(0) + p.Bd_fraction()(0), 1.0 - std::exp(-h), 1e-15);  // together: the undelayed G
  EXPECT_NEAR(p.Bd()(0), 1.0 - std::exp(-(h - 0.05)), 1e-15);
  const std::vector<double> y = step_response(p, 40);
  for (int k = 0; k < 40; ++k) {
    const double t = k * h;
    const double expected = t < delay ? 0.0 : 1.0 - std::exp(-(t - delay));
    EXPECT_NEAR(y[static_cast<std::size_t>(k)], expected, 1e-14) << k;
  }
}

TEST(LtiPlant, MarkovParametersAreTheImpulseResponse) {
  const double h = 0.1, a = std::exp(-h);
  LtiPlant p(kFirstOrder, h, with_delay(2 * h));
  Eigen::VectorXd g(6);
  p.markov_parameters(g);
  EXPECT_EQ(g[0], 0.0);
  EXPECT_EQ(g[1], 0.0);
  EXPECT_EQ(g[2], 0.0);
  EXPECT_NEAR(g[3], 1 - a, 1e-15);  // CG of (5.4): first sample the input reaches, N + 1 = 3
  EXPECT_NEAR(g[4], a * (1 - a), 1e-15);
  EXPECT_NEAR(g[5], a * a * (1 - a), 1e-15);
  // The step response is the running sum of the Markov parameters (fractional delay too).
  LtiPlant q(kSection5_4, 0.05, with_delay(0.123));
  Eigen::VectorXd gq(80);
  q.markov_parameters(gq);
  const std::vector<double> y = step_response(q, 80);
  EXPECT_EQ(q.delay_samples(), 2);
  EXPECT_FALSE(q.delay_is_whole_samples());
  double sum = 0.0;  // y_j sums the responses to u_0 .. u_{j-1}: g[j] + ... + g[1] (g[0] = 0)
  for (Eigen::Index j = 0; j < 80; ++j) {
    sum += gq[j];
    EXPECT_NEAR(y[static_cast<std::size_t>(j)], sum, 1e-12) << j;
  }
}

TEST(LtiPlant, DelayFreeRealisationIsTheSamePlant) {
  // Integer and fractional delays, strictly proper and biproper, zero delay: simulate the
  // augmented z_{k+1} = A z_k + B u_k, y_k = C z_k next to the plant.
  struct Case {
    TransferFunction tf;
    double delay_s;
  };
  const Case cases[] = {{kSection5_4, 0.06}, {kSection5_4, 0.0}, {{{1.0, 2.0}, {2.0, 2.0}}, 0.047}, {{{1.0, 2.0}, {2.0, 2.0}}, 0.0}};
  for (const Case& c : cases) {
    LtiPlant p(c.tf, 0.02, with_delay(c.delay_s));
    const StateSpace z = p.delay_free_realisation();
    ASSERT_EQ(z.A.rows(), p.order() + p.delay_samples() + 1);
    EXPECT_EQ(z.D, 0.0);
    Eigen::VectorXd state = Eigen::VectorXd::Zero(z.A.rows());
    for (int k = 0; k < 200; ++k) {
      const double u = std::cos(0.11 * k) + (k % 23 == 0 ? 2.0 : 0.0);
      ASSERT_NEAR(z.C.dot(state), p.output(), 1e-12) << c.delay_s << " " << k;
      state = (z.A * state + z.B * u).eval();
      p.step(u);
    }
  }
}

TEST(LtiPlant, MeasurementNoiseIsSeededAndReproducible) {
  LtiPlantOptions o = with_delay(0.0);
  o.measurement_noise_std = 0.2;
  o.noise_seed = 42;
  LtiPlant a(kFirstOrder, 0.01, o), b(kFirstOrder, 0.01, o);
  o.noise_seed = 43;
  LtiPlant c(kFirstOrder, 0.01, o);
  double sum = 0.0, sum2 = 0.0;
  bool differs = false;
  const int n = 20000;
  std::vector<double> first;
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(a.output(), b.output()) << k;
    differs = differs || a.output() != c.output();
    const double v = a.output() - a.output_noise_free();
    sum += v;
    sum2 += v * v;
    if (k < 10) first.push_back(a.output());
    a.step(0.3);
    b.step(0.3);
    c.step(0.3);
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / n, 0.0, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.2, 0.01);
  // reset() does not reseed (fresh noise per trial); seed_noise() restarts the stream.
  a.reset();
  EXPECT_NE(a.output(), first[0]);
  LtiPlant d(kFirstOrder, 0.01, with_delay(0.0));
  EXPECT_EQ(d.output(), d.output_noise_free());  // σ = 0: no noise drawn
  a.seed_noise(42);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(a.output(), first[static_cast<std::size_t>(k)]) << k;
    a.step(0.3);
  }
}

TEST(LtiPlant, OutputAndInputDisturbances) {
  const double h = 0.1;
  // Output disturbance as samples: added to y_k, zero past the end (or cyclic).
  LtiPlantOptions o;
  o.output_disturbance.samples = Eigen::Vector3d(1.0, 2.0, 3.0);
  LtiPlant p(kFirstOrder, h, o);
  std::vector<double> seen;
  for (int k = 0; k < 5; ++k) {
    seen.push_back(p.output() - p.output_noise_free());
    p.step(0.0);
  }
  EXPECT_EQ(seen, (std::vector<double>{1.0, 2.0, 3.0, 0.0, 0.0}));
  o.output_disturbance.periodic = true;
  LtiPlant q(kFirstOrder, h, o);
  for (int k = 0; k < 4; ++k) q.step(0.0);
  EXPECT_EQ(q.output(), 2.0);  // sample 4 -> 4 mod 3 = 1
  // As a function of time: d(t) = t, evaluated at t_k = k h.
  LtiPlantOptions f;
  f.output_disturbance.of_time = [](double t) { return t; };
  LtiPlant r(kFirstOrder, h, f);
  for (int k = 0; k < 3; ++k) r.step(0.0);
  EXPECT_NEAR(r.output(), 0.3, 1e-15);
  // Input disturbance: at the plant input after the delay, so a constant w acts at once
  // (y_1 > 0), while the same constant through u waits the 2-sample delay.
  LtiPlantOptions w = with_delay(2 * h);
  w.input_disturbance.of_time = [](double) { return 1.0; };
  LtiPlant through_w(kFirstOrder, h, w), through_u(kFirstOrder, h, with_delay(2 * h)), undelayed(kFirstOrder, h);
  for (int k = 0; k < 20; ++k) {
    EXPECT_NEAR(through_w.output(), undelayed.output(), 1e-15) << k;
    through_w.step(0.0);
    through_u.step(1.0);
    undelayed.step(1.0);
  }
  EXPECT_NEAR(through_u.output(), 1.0 - std::exp(-18 * h), 1e-14);
}

TEST(LtiPlant, ResetToAnInitialState) {
  const double h = 0.1;
  LtiPlant p(kFirstOrder, h, with_delay(h));
  p.step(5.0);  // sits in the delay FIFO
  p.reset(Eigen::VectorXd::Constant(1, 2.0));
  EXPECT_EQ(p.sample_index(), 0);
  EXPECT_DOUBLE_EQ(p.output(), 2.0);
  p.step(0.0);
  p.step(0.0);  // the 5 V was cleared by the reset: free decay only
  EXPECT_NEAR(p.output(), 2.0 * std::exp(-2 * h), 1e-15);
  EXPECT_THROW(p.reset(Eigen::VectorXd::Zero(2)), std::invalid_argument);
}

TEST(LtiPlant, RejectsInvalidModelsLoudly) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(LtiPlant(TransferFunction{{1.0}, {}}, 0.1), std::invalid_argument);
  EXPECT_THROW(LtiPlant(TransferFunction{{1.0}, {0.0, 1.0}}, 0.1), std::invalid_argument);   // leading zero
  EXPECT_THROW(LtiPlant(TransferFunction{{1.0}, {2.0}}, 0.1), std::invalid_argument);        // static gain
  EXPECT_THROW(LtiPlant(TransferFunction{{1.0, 0.0, 0.0}, {1.0, 1.0}}, 0.1), std::invalid_argument);  // improper
  EXPECT_THROW(LtiPlant(TransferFunction{{0.0, 0.0}, {1.0, 1.0}}, 0.1), std::invalid_argument);  // zero numerator
  EXPECT_THROW(LtiPlant(TransferFunction{{nan}, {1.0, 1.0}}, 0.1), std::invalid_argument);
  EXPECT_NO_THROW(LtiPlant(TransferFunction{{0.0, 0.0, 3.0}, {1.0, 1.0}}, 0.1));  // leading zeros stripped
  StateSpace bad;
  bad.A = Eigen::MatrixXd::Identity(2, 2);
  bad.B = Eigen::VectorXd::Ones(3);
  bad.C = Eigen::RowVectorXd::Ones(2);
  EXPECT_THROW(LtiPlant(bad, 0.1), std::invalid_argument);
  EXPECT_THROW(LtiPlant(StateSpace{}, 0.1), std::invalid_argument);
  EXPECT_THROW(LtiPlant(kFirstOrder, 0.0), std::invalid_argument);
  EXPECT_THROW(LtiPlant(kFirstOrder, nan), std::invalid_argument);
  EXPECT_THROW(LtiPlant(kFirstOrder, 0.1, with_delay(-0.1)), std::invalid_argument);
  LtiPlantOptions noisy;
  noisy.measurement_noise_std = -1.0;
  EXPECT_THROW(LtiPlant(kFirstOrder, 0.1, noisy), std::invalid_argument);
  LtiPlantOptions bad_samples;
  bad_samples.input_disturbance.samples = Eigen::VectorXd::Constant(2, nan);
  EXPECT_THROW(LtiPlant(kFirstOrder, 0.1, bad_samples), std::invalid_argument);
}

TEST(CascadeStateSpace, MatchesTheTransferFunctionOfSection6_4) {
  // (6.45): 2.144e11 / ((s + 125)(s + 1138)((s + 383)^2 + 1135^2)): DC gain and poles.
  const auto ss = iterum::plant::cascade_state_space(2.144e11, {{-125, 0}, {-1138, 0}, {-383, 1135}});
  ASSERT_EQ(ss.A.rows(), 4);
  const double dc = -(ss.C * ss.A.inverse() * ss.B)(0) + ss.D;
  EXPECT_NEAR(dc, 2.144e11 / (125.0 * 1138.0 * (383.0 * 383.0 + 1135.0 * 1135.0)), 1e-12);
  const Eigen::VectorXcd eig = ss.A.eigenvalues();
  double re_sum = 0;
  for (Eigen::Index i = 0; i < eig.size(); ++i) re_sum += eig[i].real();
  EXPECT_NEAR(re_sum, -125 - 1138 - 2 * 383, 1e-6);
  EXPECT_THROW(iterum::plant::cascade_state_space(1.0, {}), std::invalid_argument);
}
