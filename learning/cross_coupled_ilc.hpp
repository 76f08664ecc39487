// The cross-coupling of a cross-coupled ILC for two synchronised axes (Barton and Alleyne,
// "A cross-coupled iterative learning control design for precision motion control", IEEE
// TCST 16(6), 2008, on the contour error; here on a dual-drive gantry's synchronisation
// error, as Koren's cross-coupled control, ASME JDSMC 1980): besides each axis' own update,
// the skew ε_i = e1_i - e2_i is learned with its own filter, c = Q_c (L_c ε_i), and pulls the
// axes together: u1_{i+1} += c, u2_{i+1} -= c. L_c and Q_c are the filtered ILC's
// (learning/filtered_ilc.hpp): a gain with a phase lead, a zero-phase Butterworth.
#pragma once

#include <Eigen/Core>

#include "learning/filtered_ilc.hpp"

namespace iterum::learning {

class CrossCoupling {
 public:
  // Throws std::invalid_argument as FilteredIlc does.
  CrossCoupling(const LearningFilter& l, const QFilter& q, double sample_time_s);

  // Adds c = Q_c L_c (e1 - e2) to u1_next and subtracts it from u2_next (each axis' own
  // update, already computed). All sizes equal and >= 1.
  UpdateStatus update(const Eigen::Ref<const Eigen::VectorXd>& e1, const Eigen::Ref<const Eigen::VectorXd>& e2,
                      Eigen::Ref<Eigen::VectorXd> u1_next, Eigen::Ref<Eigen::VectorXd> u2_next);

  // Q_c L_c's frequency response parts, for the MIMO convergence condition.
  std::complex<double> l_response(double w_rad_s) const { return filter_.l_response(w_rad_s); }
  double q_gain(double w_rad_s) const { return filter_.q_gain(w_rad_s); }

 private:
  FilteredIlc filter_;  // Q_c (0 + L_c ε): the filtered ILC from zero
  Eigen::VectorXd skew_, zero_, correction_;
};

}  // namespace iterum::learning
