// The convergence condition of two synchronised axes (a gantry's coupled loops, or a
// cross-coupled law): one MIMO condition on the 2x2 map from the two axes' learned reference
// offsets to their positions, with each axis' L and Q and the coupling's L_c S and Q_c,
// S = [[1, -1], [-1, 1]] (the skew e1 - e2, added to axis 1, taken from axis 2):
//   u_{i+1} = Q u_i + K e_i,  Q = diag(Q1, Q2),  K = diag(Q1 L1, Q2 L2) + Q_c L_c S,
// whose symbol Q - K G decides (largest singular value over frequency, Bristow, Tharayil and
// Alleyne 2006's condition with the norm of a matrix; Barton and Alleyne 2008, section IV).
#include <cmath>
#include <complex>
#include <optional>

#include <Eigen/Eigenvalues>

#include "core/plants.hpp"
#include "learning/filtered_ilc.hpp"
#include "learning/pid_controller.hpp"
#include "supervisor/convergence.hpp"

namespace iterum::supervisor {
namespace {

// Each axis' learning filter as the MIMO check reads it: a gain with a lead (p_type_ilc's K,
// filtered_ilc's gain or PD L) and its Q (zero-phase |H|^2, or 1).
struct AxisLaw {
  learning::FilteredIlc filter;
  double diagonal_gain;  // the lifted map's diagonal: gamma_p + gamma_d on e(t + lead)
  int lead;
};

bool axis_law(const config::ExperimentConfig& a, std::optional<AxisLaw>& out) {
  const auto& l = a.learning;
  const double h = a.sample_time_s;
  if (l.law == config::LearningLaw::kPTypeIlc) {
    out.emplace(AxisLaw{learning::FilteredIlc({l.gain, 0.0, l.shift_steps}, {}, h), l.gain, l.shift_steps});
    return true;
  }
  if (l.law == config::LearningLaw::kFilteredIlc && !l.filtered.model_inverse) {
    const auto& f = l.filtered;
    out.emplace(AxisLaw{learning::FilteredIlc({f.gamma_p, f.gamma_d, f.lead}, {f.q_order, f.q_cutoff_hz}, h),
                        f.gamma_p + f.gamma_d, f.lead});
    return true;
  }
  return false;
}

// g[i][j]: axis i's position j samples after a unit offset of axis j's reference, each axis
// under its own PID, the drive's linear part coupled as the model is. At sample 1, not 0 (the
// PID's first sample has no derivative: the map is shift-invariant from sample 1 on).
bool coupled_response(const config::ExperimentConfig& cfg, ImpulseMatrix& m) {
  if (!cfg.controller.feedback || cfg.learning.target != config::LearningTarget::kReference) return false;
  const auto model = plants::make_axes_plant(cfg)->linear_part();
  if (!model) return false;
  const int n = cfg.samples_per_trial(), at = 1;
  const double offset = 1e-6;
  for (int j = 0; j < 2; ++j) {
    const auto p = model->clone();
    learning::PidController pid[2] = {learning::PidController(cfg.axis(0).controller.gains, cfg.sample_time_s),
                                      learning::PidController(cfg.axis(1).controller.gains, cfg.sample_time_s)};
    Eigen::MatrixXd y(2, n);
    double u[2];
    for (int k = 0; k < n; ++k) {
      for (int i = 0; i < 2; ++i) {
        y(i, k) = p->output(i);
        u[i] = pid[i].update(k == at && i == j ? offset : 0.0, y(i, k)).voltage_V;
      }
      p->step(u);
    }
    for (int i = 0; i < 2; ++i) m.g[i][j] = y.row(i).tail(n - at).transpose() / offset;
  }
  return true;
}

}  // namespace

ConvergenceReport check_synchronised(const config::ExperimentConfig& cfg) {
  ConvergenceReport r;
  std::optional<AxisLaw> law[2];
  if (!axis_law(cfg.axis(0), law[0]) || !axis_law(cfg.axis(1), law[1])) {
    r.warnings.push_back("the coupled check covers p_type_ilc and filtered_ilc with a gain or PD L on the reference; "
                         "this law is not checked on the coupled axes");
    return r;  // applies = false: nothing is claimed
  }
  ImpulseMatrix g;
  if (!coupled_response(cfg, g)) {
    r.warnings.push_back("the coupled check needs each axis in a feedback loop learning its reference");
    return r;
  }
  r.applies = true;
  const auto& x = cfg.learning.cross_coupling;
  const double h = cfg.sample_time_s;
  const learning::FilteredIlc coupling({x.enabled ? x.gamma_p : 0.0, 0.0, x.lead}, {x.q_order, x.q_cutoff_hz}, h);
  Eigen::Matrix2cd S;
  S << 1.0, -1.0, -1.0, 1.0;
  const MatrixSymbol q = [&](double w) {
    Eigen::Matrix2cd m = Eigen::Matrix2cd::Zero();
    for (int i = 0; i < 2; ++i) m(i, i) = law[i]->filter.q_gain(w);
    return m;
  };
  const MatrixSymbol l = [&](double w) {
    Eigen::Matrix2cd m = coupling.l_response(w) * S;
    for (int i = 0; i < 2; ++i) m(i, i) += law[i]->filter.l_response(w);
    return m;
  };
  const MatrixSymbol k = [&](double w) {
    Eigen::Matrix2cd m = coupling.q_gain(w) * coupling.l_response(w) * S;
    for (int i = 0; i < 2; ++i) m(i, i) += law[i]->filter.q_gain(w) * law[i]->filter.l_response(w);
    return m;
  };
  const FrequencyCondition fc = mimo_frequency_condition(g, h, q, k, l);
  // The lifted map without Q is block lower triangular when every L reads the same sample
  // ahead and nothing responds sooner: its spectral radius is that of the diagonal block
  // I - Γ G[lead]. Otherwise the frequency condition's sup stands in for it (as for ZPETC).
  double rho = fc.sup;
  const int lead = law[0]->lead;
  bool triangular = law[1]->lead == lead && (!x.enabled || x.lead == lead) && lead >= 1;
  for (int i = 0; i < 2 && triangular; ++i) {
    for (int j = 0; j < 2; ++j) {
      const auto& gij = g.g[i][j];
      const double peak = std::max(gij.cwiseAbs().maxCoeff(), 1e-300);
      for (int s = 0; s < lead && s < gij.size(); ++s) triangular = triangular && std::abs(gij[s]) <= 1e-12 * peak;
    }
  }
  if (triangular) {
    Eigen::Matrix2d gamma = (x.enabled ? x.gamma_p : 0.0) * S.real();
    for (int i = 0; i < 2; ++i) gamma(i, i) += law[i]->diagonal_gain;
    Eigen::Matrix2d gl;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) gl(i, j) = lead < g.g[i][j].size() ? g.g[i][j][lead] : 0.0;
    }
    rho = (Eigen::Matrix2d::Identity() - gamma * gl).eigenvalues().cwiseAbs().maxCoeff();
  }
  r.figures.push_back({"spectral radius of the coupled lifted map", rho,
                       triangular ? "I - Gamma G[lead], both axes and the coupling; < 1 required"
                                  : "the leads differ: sup sigma_max stands in; < 1 required"});
  r.curve = fc.curve;
  classify(r, rho, fc, cfg.trials);
  r.figures.push_back({"sup sigma_max(Q - K G)", r.monotonic_factor,
                       "the coupled axes' largest singular value; < 1: monotonic convergence on long trials"});
  r.figures.push_back({"sup sigma_max(I - L G) (without Q)", fc.unfiltered_sup, "what the Q-filters tame"});
  double coupling_peak = 0.0;
  for (int i = 0; i < 2; ++i) coupling_peak = std::max(coupling_peak, g.g[i][1 - i].cwiseAbs().maxCoeff());
  r.figures.push_back({"peak of the cross responses g12, g21", coupling_peak,
                       "how much one axis' offset moves the other (0: decoupled)"});
  if (law[0]->filter.has_q_filter() || law[1]->filter.has_q_filter() || (x.enabled && x.q_order > 0)) {
    r.warnings.push_back("with Q-filters the errors converge to what the filters let through, not to zero: content above "
                         "the cutoffs is not learned");
  }
  if (cfg.gantry.enabled) r.warnings.push_back("the check uses the gantry's linear part (friction and ripple left out)");
  return r;
}

}  // namespace iterum::supervisor
