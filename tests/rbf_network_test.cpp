// RbfNetwork (thesis (3.1)-(3.6)): hand-computed cases, then the RBF-only, ILC-only and
// RBF-ILC (3.9) schemes of section 3.4 through a small in-process harness, checked
// against the thesis' trends.
//
// The harness adapts the RBF weights per sample, inside the trial, as (3.6) is written
// (omega(t+1) = omega(t) + gamma e(t) phi(t_r), "trained on-line"). That is the
// variant the thesis' figures imply: it is the one that lowers the error within the
// first cycle ("3.2 um after only one cycle", Figure 3.6's 1st cycle), and the other
// one, (3.6) summed over a trial and applied between trials, diverges at the shipped
// 2.5 kHz with the thesis' gamma (its per-trial gain is gamma 2 pi sigma^2 / (h d) = 6.9;
// see PerTrialVariantDivergesAtTheShippedRate). The ILC of (3.8) updates once per trial.
#include "learning/rbf_network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "components/config.hpp"
#include "components/roles.hpp"
#include "learning/metrics.hpp"
#include "learning/p_type_ilc.hpp"
#include "learning/pd_feedforward.hpp"
#include "learning/trajectory.hpp"
#include "plant/pmlm_plant.hpp"
#include "test_util.hpp"

using namespace iterum;
using learning::RbfNetwork;
using learning::RbfParameters;
using learning::TrackingMetrics;
using learning::UpdateStatus;

namespace {

constexpr double kH = 0.0004;      // the shipped 2.5 kHz
constexpr Eigen::Index kN = 15001; // samples of the 6 s trial, both ends

RbfParameters thesis_rbf() { return RbfParameters{}; }  // L = 101, sigma = 0.042, gamma = 0.015

// ---------------------------------------------------------------------------------
// Hand-computed cases

TEST(RbfNetwork, StructureOfSection3_4) {
  const RbfNetwork net(thesis_rbf(), kH, kN);
  EXPECT_EQ(net.centres(), 101);
  EXPECT_DOUBLE_EQ(net.spacing_s(), 0.06);  // [0, 6] in 100 equal intervals
  EXPECT_DOUBLE_EQ(net.centre_s(0), 0.0);
  EXPECT_DOUBLE_EQ(net.centre_s(100), 6.0);
  // sigma = d / sqrt(2): 0.0424 for L = 101 (the thesis' 0.042), 0.0849 for L = 51
  EXPECT_NEAR(RbfNetwork::rule_of_thumb_spread_s(101, 6.0), 0.042426, 1e-6);
  EXPECT_NEAR(RbfNetwork::rule_of_thumb_spread_s(51, 6.0), 0.084853, 1e-6);
  EXPECT_EQ(net.centres_per_sample(), 9);  // +-6 sigma = +-0.252 s: centres j-4..j+4
  EXPECT_TRUE(net.weights().isZero(0.0));   // zero initial weights (section 3.5.1)
}

TEST(RbfNetwork, BasisAtACentreAndOneSpacingAway) {
  const RbfNetwork net(thesis_rbf(), kH, kN);
  EXPECT_DOUBLE_EQ(net.basis(50, 3.0), 1.0);
  // exp(-0.06^2 / (2 * 0.042^2)) = exp(-1.0204082) = 0.3604478
  EXPECT_NEAR(net.basis(50, 3.06), 0.3604477885978211, 1e-15);
  EXPECT_NEAR(net.basis(51, 3.0), 0.3604477885978211, 1e-15);
  // with sigma = d / sqrt(2) one spacing away is exactly exp(-1)
  RbfParameters p = thesis_rbf();
  p.spread_s = RbfNetwork::rule_of_thumb_spread_s(101, 6.0);
  EXPECT_NEAR(RbfNetwork(p, kH, kN).basis(10, 0.66), std::exp(-1.0), 1e-15);
}

TEST(RbfNetwork, OneUpdateStepByHand) {
  RbfNetwork net(thesis_rbf(), kH, kN);
  // (3.6) at t_r = c_50 = 3 s with e = 2: omega_j = gamma e phi_j(3 s)
  ASSERT_EQ(net.adapt(3.0, 2.0), UpdateStatus::kOk);
  const double phi1 = 0.3604477885978211, phi2 = 0.016879884148789926;
  // (to rounding: c_51 = 51 * 0.06 s is not exactly 3.06 s in binary)
  EXPECT_NEAR(net.weights()[50], 0.03, 1e-16);
  EXPECT_NEAR(net.weights()[51], 0.03 * phi1, 1e-16);
  EXPECT_NEAR(net.weights()[49], 0.03 * phi1, 1e-16);
  EXPECT_NEAR(net.weights()[48], 0.03 * phi2, 1e-16);
  EXPECT_EQ(net.weights()[55], 0.0);  // 0.3 s > 6 sigma away: truncated
  // (3.3) at 3 s: 0.03 (1 + 2 (phi1^2 + phi2^2 + phi3^2 + phi4^2))
  EXPECT_NEAR(net.output_m(3.0), 0.03781245296050557, 1e-16);
  // the sampled version: sample 7500 is t = 3 s
  RbfNetwork sampled(thesis_rbf(), kH, kN);
  ASSERT_EQ(sampled.adapt_at_sample(7500, 2.0), UpdateStatus::kOk);
  EXPECT_NEAR(sampled.output_at_sample_m(7500), 0.03781245296050557, 1e-16);
}

TEST(RbfNetwork, BatchEqualsSequentialPerSampleUpdatesForAFixedError) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-5);
  Eigen::VectorXd e(kN);
  for (Eigen::Index k = 0; k < kN; ++k) e[k] = 1e-5 * std::sin(2.0 * k * kH) + noise(rng);

  RbfNetwork batch(thesis_rbf(), kH, kN), per_sample(thesis_rbf(), kH, kN), by_time(thesis_rbf(), kH, kN);
  ASSERT_EQ(batch.adapt_trial(e), UpdateStatus::kOk);
  for (Eigen::Index k = 0; k < kN; ++k) {
    ASSERT_EQ(per_sample.adapt_at_sample(k, e[k]), UpdateStatus::kOk);
    ASSERT_EQ(by_time.adapt(static_cast<double>(k) * kH, e[k]), UpdateStatus::kOk);
  }
  for (int j = 0; j < batch.centres(); ++j) {
    EXPECT_DOUBLE_EQ(batch.weights()[j], per_sample.weights()[j]) << j;
    EXPECT_DOUBLE_EQ(batch.weights()[j], by_time.weights()[j]) << j;
  }
  Eigen::VectorXd out(kN);
  ASSERT_EQ(batch.output_trial_m(out), UpdateStatus::kOk);
  for (Eigen::Index k = 0; k < kN; k += 997) {
    EXPECT_EQ(out[k], batch.output_m(static_cast<double>(k) * kH)) << k;  // table == direct, bit for bit
  }
}

TEST(RbfNetwork, TruncationAtSixSpreadsIsNegligible) {
  RbfParameters full = thesis_rbf();
  full.truncation_spreads = std::numeric_limits<double>::infinity();
  RbfNetwork a(thesis_rbf(), kH, kN), b(full, kH, kN);
  EXPECT_EQ(b.centres_per_sample(), 101);
  Eigen::VectorXd e(kN), xa(kN), xb(kN);
  for (Eigen::Index k = 0; k < kN; ++k) e[k] = 1e-5 * std::cos(3.0 * k * kH);
  ASSERT_EQ(a.adapt_trial(e), UpdateStatus::kOk);
  ASSERT_EQ(b.adapt_trial(e), UpdateStatus::kOk);
  ASSERT_EQ(a.output_trial_m(xa), UpdateStatus::kOk);
  ASSERT_EQ(b.output_trial_m(xb), UpdateStatus::kOk);
  EXPECT_LT((xa - xb).cwiseAbs().maxCoeff(), 1e-7 * xb.cwiseAbs().maxCoeff());
}

// (3.6) summed over a trial of constant error e moves x_RBF by
// gamma (sigma sqrt(2 pi) / h) (sigma sqrt(2 pi) / d) e = gamma 2 pi sigma^2 / (h d) e:
// the sampling time is part of the learning rate.
TEST(RbfNetwork, PerTrialGainScalesWithOneOverTheSampleTime) {
  for (const double h : {0.0004, 0.001}) {
    const Eigen::Index n = static_cast<Eigen::Index>(std::lround(6.0 / h)) + 1;
    RbfNetwork net(thesis_rbf(), h, n);
    ASSERT_EQ(net.adapt_trial(Eigen::VectorXd::Ones(n)), UpdateStatus::kOk);
    const double expected = 0.015 * 2.0 * M_PI * 0.042 * 0.042 / (h * 0.06);  // 6.93 at 2.5 kHz, 2.77 at 1 kHz
    EXPECT_NEAR(net.output_m(3.0), expected, 1e-3 * expected) << "h = " << h;
  }
}

TEST(RbfNetwork, UnitsOnlyScaleTheWeights) {
  // gamma is dimensionless: the network fed µm answers in µm, 1e6 times the metre answer
  RbfNetwork in_m(thesis_rbf(), kH, kN), in_um(thesis_rbf(), kH, kN);
  for (Eigen::Index k = 0; k < kN; ++k) {
    const double e_m = 1e-5 * std::sin(5.0 * k * kH);
    ASSERT_EQ(in_m.adapt_at_sample(k, e_m), UpdateStatus::kOk);
    ASSERT_EQ(in_um.adapt_at_sample(k, e_m * 1e6), UpdateStatus::kOk);
  }
  for (Eigen::Index k = 0; k < kN; k += 1001) {
    EXPECT_NEAR(in_um.output_at_sample_m(k), 1e6 * in_m.output_at_sample_m(k),
                1e-12 * std::abs(in_um.output_at_sample_m(k)) + 1e-18);
  }
}

TEST(RbfNetwork, RejectsMalformedStructureLoudly) {
  auto with = [](auto edit) {
    RbfParameters p;
    edit(p);
    return p;
  };
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.centres = 1; }), kH, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.spread_s = 0.0; }), kH, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.period_s = -6.0; }), kH, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.gain = -0.1; }), kH, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.gain = std::nan(""); }), kH, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(with([](RbfParameters& p) { p.truncation_spreads = 0.0; }), kH, kN),
               std::invalid_argument);
  EXPECT_THROW(RbfNetwork(thesis_rbf(), 0.0, kN), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(thesis_rbf(), kH, 0), std::invalid_argument);
  EXPECT_THROW(RbfNetwork(thesis_rbf(), kH, kN + 2), std::invalid_argument);  // runs 0.8 ms past T_p
  EXPECT_NO_THROW(RbfNetwork(thesis_rbf(), 0.0023, 2610));  // N = round(6 / 2.3 ms): last sample 0.7 ms past
}

TEST(RbfNetwork, StatusReturnsLeaveTheWeightsUntouched) {
  RbfNetwork net(thesis_rbf(), kH, kN);
  ASSERT_EQ(net.adapt_at_sample(100, 1e-6), UpdateStatus::kOk);
  const Eigen::VectorXd before = net.weights();
  Eigen::VectorXd e = Eigen::VectorXd::Constant(kN, 1e-6);
  e[kN / 2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(net.adapt_trial(e), UpdateStatus::kNonFinite);
  EXPECT_EQ(net.adapt_trial(Eigen::VectorXd::Zero(kN - 1)), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(net.adapt_at_sample(kN, 1e-6), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(net.adapt_at_sample(-1, 1e-6), UpdateStatus::kSizeMismatch);
  EXPECT_EQ(net.adapt_at_sample(5, std::numeric_limits<double>::infinity()), UpdateStatus::kNonFinite);
  EXPECT_EQ(net.adapt(1.0, std::nan("")), UpdateStatus::kNonFinite);
  EXPECT_EQ(net.set_weights(Eigen::VectorXd::Zero(100)), UpdateStatus::kSizeMismatch);
  EXPECT_TRUE(net.weights() == before);
  EXPECT_TRUE(std::isnan(net.output_at_sample_m(kN)));
  Eigen::VectorXd shorter(kN - 1);
  EXPECT_EQ(net.output_trial_m(shorter), UpdateStatus::kSizeMismatch);
  net.reset_weights();
  EXPECT_TRUE(net.weights().isZero(0.0));
}

// ---------------------------------------------------------------------------------
// In-process harness: the standard controller of section 3.4 with x'_d = x_d + x_ILC +
// x_RBF, wired as ControllerRole/PlantRole wire it (checked bit for bit below), plus
// the RBF adapting per sample inside the trial, which ControllerRole cannot do.

enum class Adaptation { kPerSample, kPerTrial };

struct Scheme {
  bool rbf = false;
  bool ilc = false;
  Adaptation adaptation = Adaptation::kPerSample;
  RbfParameters rbf_params{};
};

class Harness {
 public:
  explicit Harness(const config::ExperimentConfig& cfg)
      : cfg_(cfg), n_(cfg.samples_per_trial()), xd_(n_), ff_(Eigen::VectorXd::Zero(n_)) {
    const auto& t = cfg.trajectory;
    const learning::MinimumJerkTrajectory traj(t.start_m, t.distance_m, t.move_time_s, t.return_to_start);
    for (int k = 0; k < n_; ++k) {
      const auto p = traj.at(k * cfg.sample_time_s);
      xd_[k] = p.position_m;
      if (cfg.controller.model_feedforward) {
        ff_[k] = learning::inverse_model_feedforward_V(cfg.controller.feedforward_model, p.velocity_m_s,
                                                       p.acceleration_m_s2);
      }
    }
  }

  // Metrics in µm per trial; positions of every trial into *positions when given.
  std::vector<TrackingMetrics> run(const Scheme& s, int trials, std::vector<Eigen::VectorXd>* positions = nullptr) {
    const double h = cfg_.sample_time_s;
    plant::PmlmPlant plant(cfg_.plant.pmlm, h, cfg_.plant.substeps);
    learning::PdFeedforwardController pd(cfg_.controller.gains, h);
    RbfNetwork rbf(s.rbf_params, h, n_);
    const learning::PTypeIlc ilc(cfg_.learning.gain, cfg_.learning.shift_steps);
    Eigen::VectorXd x_ilc = Eigen::VectorXd::Zero(n_), next(n_), e(n_), y(n_);
    const bool per_sample = s.rbf && s.adaptation == Adaptation::kPerSample;
    std::vector<TrackingMetrics> out;
    for (int trial = 1; trial <= trials; ++trial) {
      if (cfg_.plant.reset_between_trials || trial == 1) plant.reset(cfg_.plant.initial_state);
      pd.reset();
      for (int k = 0; k < n_; ++k) {
        y[k] = plant.position_m();
        e[k] = xd_[k] - y[k];  // e = x_d - x, the actual tracking error of (3.6) and (3.8)
        // thesis (3.9): x'_d = x_d + x_ILC,i + x_RBF
        const double ref = xd_[k] + (s.ilc ? x_ilc[k] : 0.0) + (s.rbf ? rbf.output_at_sample_m(k) : 0.0);
        const double u = pd.update(ref, y[k], ff_[k]).total_V();
        if (per_sample) {
          EXPECT_EQ(rbf.adapt_at_sample(k, e[k]), UpdateStatus::kOk);  // (3.6), in the trial
        }
        if (k + 1 < n_) plant.step(u);
      }
      out.push_back(learning::tracking_metrics(e * 1e6));
      if (positions) positions->push_back(y);
      if (s.rbf && !per_sample) {
        EXPECT_EQ(rbf.adapt_trial(e), UpdateStatus::kOk);  // (3.6), between trials
      }
      if (s.ilc) {
        EXPECT_EQ(ilc.update(x_ilc, e, next), UpdateStatus::kOk);  // (3.8)
        x_ilc.swap(next);
      }
    }
    return out;
  }

 private:
  config::ExperimentConfig cfg_;
  int n_;
  Eigen::VectorXd xd_, ff_;
};

config::ExperimentConfig shipped(const std::vector<std::string>& overrides = {}) {
  return config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml", config::parse_overrides(overrides));
}

Scheme rbf_only() {
  Scheme s;
  s.rbf = true;
  return s;
}
Scheme ilc_only() {
  Scheme s;
  s.ilc = true;
  return s;
}
Scheme rbf_ilc(int centres, double spread_s) {
  Scheme s;
  s.rbf = s.ilc = true;
  s.rbf_params.centres = centres;
  s.rbf_params.spread_s = spread_s;
  return s;
}

// Each scheme is simulated once per test binary, at the shipped 2.5 kHz (22 ms a trial).
const std::vector<TrackingMetrics>& cached(int which) {
  static std::vector<TrackingMetrics> runs[5];
  static bool done[5] = {};
  if (!done[which]) {
    Harness h(shipped());
    const double sigma51 = RbfNetwork::rule_of_thumb_spread_s(51, 6.0);
    switch (which) {
      case 0: runs[0] = h.run(Scheme{}, 1); break;
      case 1: runs[1] = h.run(rbf_only(), 20); break;
      case 2: runs[2] = h.run(ilc_only(), 20); break;
      case 3: runs[3] = h.run(rbf_ilc(101, 0.042), 20); break;
      default: runs[4] = h.run(rbf_ilc(51, sigma51), 48); break;
    }
    done[which] = true;
  }
  return runs[which];
}
const std::vector<TrackingMetrics>& standard_run() { return cached(0); }
const std::vector<TrackingMetrics>& rbf_only_run() { return cached(1); }
const std::vector<TrackingMetrics>& ilc_only_run() { return cached(2); }
const std::vector<TrackingMetrics>& rbf_ilc_101_run() { return cached(3); }
const std::vector<TrackingMetrics>& rbf_ilc_51_run() { return cached(4); }

// The harness is the role objects' wiring: same positions, bit for bit, for the schemes
// that ControllerRole can express (learning between trials only).
TEST(RbfHarness, MatchesTheRoleObjectsBitForBit) {
  const auto cfg = shipped({"experiment.sample_time_s=0.001"});
  const int trials = 2;
  for (const bool with_rbf : {false, true}) {
    roles::PlantRole plant(cfg);
    roles::ControllerRole ctl(cfg);
    const int n = ctl.samples_per_trial();
    const learning::PTypeIlc ilc(cfg.learning.gain, cfg.learning.shift_steps);
    RbfNetwork rbf(thesis_rbf(), cfg.sample_time_s, n);
    Eigen::VectorXd x_ilc = Eigen::VectorXd::Zero(n), next(n), x_rbf(n);
    roles::LearningUpdate u;
    std::vector<Eigen::VectorXd> role_positions;
    for (int trial = 1; trial <= trials; ++trial) {
      plant.begin_trial(trial);
      ctl.begin_trial(trial, u);
      for (int k = 0; k < n; ++k) {
        const double v = ctl.step(k, plant.measure_m());
        if (k + 1 < n) plant.apply(v);
      }
      role_positions.push_back(ctl.record().position_m);
      const Eigen::VectorXd e = ctl.record().error_m();
      if (with_rbf) {
        ASSERT_EQ(rbf.adapt_trial(e), UpdateStatus::kOk);
        ASSERT_EQ(rbf.output_trial_m(x_rbf), UpdateStatus::kOk);
        u.reference_offset_m = x_rbf;  // per-trial RBF-only through the existing role
      } else {
        ASSERT_EQ(ilc.update(x_ilc, e, next), UpdateStatus::kOk);
        x_ilc.swap(next);
        u.reference_offset_m = x_ilc;
      }
    }
    Scheme s = with_rbf ? rbf_only() : ilc_only();
    s.adaptation = Adaptation::kPerTrial;
    std::vector<Eigen::VectorXd> harness_positions;
    Harness(cfg).run(s, trials, &harness_positions);
    for (int i = 0; i < trials; ++i) {
      EXPECT_EQ((harness_positions[i] - role_positions[i]).cwiseAbs().maxCoeff(), 0.0)
          << (with_rbf ? "RBF" : "ILC") << " trial " << i + 1;
    }
  }
}

// ---------------------------------------------------------------------------------
// Section 3.4 trends, RBF adapting per sample, shipped config (2.5 kHz)

TEST(Section3_4_Rbf, RbfOnlyCutsTheErrorWithinTheFirstCycle) {
  // "e_RMS reduced to 3.2 um at a maximum error of 9.02 um after only one cycle", against
  // 11.63 / 20.49 um for the standard controller: at least that relative reduction, in
  // trial 1 itself (the weights start at zero and learn while the trial runs).
  const auto& std_run = standard_run();
  const auto& rbf = rbf_only_run();
  EXPECT_LE(rbf[0].e_rms, 3.2 / 11.63 * std_run[0].e_rms);
  EXPECT_LE(rbf[0].e_max, 9.02 / 20.49 * std_run[0].e_max);
}

TEST(Section3_4_Rbf, RbfOnlyImprovementTapersAfterTheFifthCycle) {
  // "incremental improvement tapers and slows considerably after the 5th cycle": the
  // mean gain per trial over trials 5..20 is under a tenth of that over trials 1..5.
  const auto& r = rbf_only_run();
  ASSERT_EQ(r.size(), 20u);
  EXPECT_LT((r[4].e_rms - r[19].e_rms) / 15.0, 0.1 * (r[0].e_rms - r[4].e_rms) / 4.0);
  EXPECT_LT((r[4].e_max - r[19].e_max) / 15.0, 0.1 * (r[0].e_max - r[4].e_max) / 4.0);
  EXPECT_LT(r[4].e_rms, r[0].e_rms);
}

TEST(Section3_4_Rbf, IlcOnlyIsSlowerButKeepsImprovingAndWinsOnEmaxLater) {
  const auto& rbf = rbf_only_run();
  const auto& ilc = ilc_only_run();
  ASSERT_EQ(ilc.size(), 20u);
  EXPECT_EQ(ilc[0].e_rms, standard_run()[0].e_rms);  // trial 1: no learning yet
  for (int i = 0; i < 20; ++i) EXPECT_LT(rbf[i].e_rms, ilc[i].e_rms) << "trial " << i + 1;
  for (int i = 0; i < 5; ++i) EXPECT_LT(rbf[i].e_max, ilc[i].e_max) << "trial " << i + 1;
  EXPECT_LT(ilc[19].e_rms, ilc[18].e_rms);  // still improving at trial 20
  // "able to reduce the maximum tracking error iteratively ... fares favorably compared
  // to the RBF-only scheme where the incremental improvement ... is limited"
  EXPECT_LT(ilc[19].e_max, rbf[19].e_max);
}

TEST(Section3_4_Rbf, RbfIlcKeepsTheFastStartAndBeatsBothAtTrialTwenty) {
  const auto& rbf = rbf_only_run();
  const auto& ilc = ilc_only_run();
  const auto& both = rbf_ilc_101_run();
  ASSERT_EQ(both.size(), 20u);
  EXPECT_EQ(both[0].e_rms, rbf[0].e_rms);  // trial 1: x_ILC is still zero
  EXPECT_LT(both[1].e_rms, ilc[1].e_rms);  // the RBF's fast initial convergence is retained
  EXPECT_LT(both[19].e_max, rbf[19].e_max);
  EXPECT_LT(both[19].e_rms, rbf[19].e_rms);
  EXPECT_LT(both[19].e_max, ilc[19].e_max);
  EXPECT_LT(both[19].e_rms, ilc[19].e_rms);
}

TEST(Section3_4_Rbf, HalfSizedNetworkCatchesUpWithinFortyEightCycles) {
  // L = 51, sigma = d/sqrt(2) (the thesis does not say; 0.042 also catches up, at trial
  // 37 instead of 40): worse than L = 101 at trial 20, as good by trial 48.
  const auto& l101 = rbf_ilc_101_run();
  const auto& l51 = rbf_ilc_51_run();
  ASSERT_EQ(l51.size(), 48u);
  EXPECT_GT(l51[19].e_rms, l101[19].e_rms);
  int first = 0;
  for (int i = 0; i < 48 && first == 0; ++i) {
    if (l51[i].e_max <= l101[19].e_max && l51[i].e_rms <= l101[19].e_rms) first = i + 1;
  }
  EXPECT_GT(first, 0) << "L = 51 never met L = 101's trial-20 e_MAX " << l101[19].e_max << " and e_RMS "
                      << l101[19].e_rms;
}

// Not a thesis claim: why the per-sample variant is the one the thesis implies. (3.6)
// applied once per trial has the per-trial gain gamma 2 pi sigma^2 / (h d) = 6.9 at
// 2.5 kHz (above 2 for every h below 1.4 ms), so it diverges.
TEST(Section3_4_Rbf, PerTrialVariantDivergesAtTheShippedRate) {
  Scheme s = rbf_only();
  s.adaptation = Adaptation::kPerTrial;
  const auto r = Harness(shipped()).run(s, 3);
  EXPECT_EQ(r[0].e_rms, standard_run()[0].e_rms);  // trial 1 is the standard controller
  EXPECT_GT(r[1].e_rms, 2.0 * r[0].e_rms);
  EXPECT_GT(r[2].e_rms, 2.0 * r[1].e_rms);
}

}  // namespace
