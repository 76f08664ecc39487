#include "plant/two_inertia_plant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace iterum::plant {
namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("TwoInertiaPlant: ") + what);
}

const TwoInertiaParameters& validated(const TwoInertiaParameters& p) {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  auto non_negative = [](double v) { return v >= 0.0 && std::isfinite(v); };
  require(positive(p.motor_mass_kg), "motor mass must be positive and finite");
  require(positive(p.load_mass_kg), "load mass must be positive and finite");
  require(positive(p.stiffness_N_per_m), "stiffness must be positive and finite");
  require(non_negative(p.coupling_damping_N_s_per_m), "coupling damping must be >= 0 and finite");
  require(non_negative(p.motor_damping_N_s_per_m), "motor damping must be >= 0 and finite");
  require(non_negative(p.load_damping_N_s_per_m), "load damping must be >= 0 and finite");
  require(positive(p.force_gain_N_per_V), "force gain must be positive and finite");
  require(p.max_force_N > 0.0, "force limit must be positive");
  return p;
}

}  // namespace

StateSpace TwoInertiaPlant::continuous_model(const TwoInertiaParameters& p) {
  const double mm = p.motor_mass_kg, ml = p.load_mass_kg, k = p.stiffness_N_per_m, c = p.coupling_damping_N_s_per_m;
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(4, 4);
  s.A(0, 1) = 1.0;  // x_m' = v_m
  s.A(1, 0) = -k / mm;
  s.A(1, 1) = -(p.motor_damping_N_s_per_m + c) / mm;
  s.A(1, 2) = k / mm;
  s.A(1, 3) = c / mm;
  s.A(2, 3) = 1.0;  // x_l' = v_l
  s.A(3, 0) = k / ml;
  s.A(3, 1) = c / ml;
  s.A(3, 2) = -k / ml;
  s.A(3, 3) = -(p.load_damping_N_s_per_m + c) / ml;
  s.B = Eigen::VectorXd::Zero(4);
  s.B(1) = 1.0 / mm;  // the force acts on the motor
  s.C = Eigen::RowVectorXd::Zero(4);
  s.C(2) = 1.0;  // the load position is measured
  s.D = 0.0;
  return s;
}

TwoInertiaPlant::TwoInertiaPlant(const TwoInertiaParameters& p, double sample_time_s, double initial_position_m,
                                 double initial_velocity_m_s)
    : p_(validated(p)), sample_time_s_(sample_time_s), initial_position_m_(initial_position_m),
      initial_velocity_m_s_(initial_velocity_m_s), model_(continuous_model(p_), sample_time_s) {
  require(std::isfinite(initial_position_m) && std::isfinite(initial_velocity_m_s), "initial state must be finite");
  reset_state({initial_position_m, initial_velocity_m_s, initial_position_m, initial_velocity_m_s});
}

void TwoInertiaPlant::step(double u_V) {
  const double force_N = p_.force_gain_N_per_V * u_V;
  limited_ = std::abs(force_N) >= p_.max_force_N;  // at the limit counts, as the LPM's
  model_.step(limited_ ? std::copysign(p_.max_force_N, force_N) : force_N);
}

void TwoInertiaPlant::reset(MeasurementNoise& initial_error) {
  const double x0 = initial_error.measure(initial_position_m_);
  reset_state({x0, initial_velocity_m_s_, x0, initial_velocity_m_s_});
}

bool TwoInertiaPlant::motion(double& position_m, double& velocity_m_s) const {
  position_m = model_.state()[2];
  velocity_m_s = model_.state()[3];
  return true;
}

void TwoInertiaPlant::stop_at(double position_m) { reset_state({position_m, 0.0, position_m, 0.0}); }

std::unique_ptr<Plant> TwoInertiaPlant::linear_part() const {
  TwoInertiaParameters lin = p_;
  lin.max_force_N = std::numeric_limits<double>::infinity();
  return std::make_unique<TwoInertiaPlant>(lin, sample_time_s_);
}

void TwoInertiaPlant::reset_state(const Eigen::Vector4d& x) {
  model_.reset(x);
  limited_ = false;
}

double TwoInertiaPlant::resonance_rad_s() const {
  return std::sqrt(p_.stiffness_N_per_m * (1.0 / p_.motor_mass_kg + 1.0 / p_.load_mass_kg));
}

double TwoInertiaPlant::antiresonance_rad_s() const { return std::sqrt(p_.stiffness_N_per_m / p_.load_mass_kg); }

double TwoInertiaPlant::stored_energy_J() const {
  const Eigen::VectorXd& x = model_.state();
  const double stretch = x[0] - x[2];
  return 0.5 * (p_.motor_mass_kg * x[1] * x[1] + p_.load_mass_kg * x[3] * x[3] + p_.stiffness_N_per_m * stretch * stretch);
}

}  // namespace iterum::plant
