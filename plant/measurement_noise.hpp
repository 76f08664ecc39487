// What a position sensor adds to the truth: Gaussian noise and an encoder's quantisation.
// Seeded and portable: Box-Muller on raw mt19937_64 output (the standard library's
// normal_distribution differs between implementations), so runs reproduce everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>

namespace iterum::plant {

struct MeasurementNoiseParameters {
  double std_dev_m = 0.0;     // Gaussian noise, 0: none
  double resolution_m = 0.0;  // encoder quantum, 0: continuous
  std::uint64_t seed = 1;
};

class MeasurementNoise {
 public:
  explicit MeasurementNoise(const MeasurementNoiseParameters& p) : p_(p), rng_(p.seed) {
    if (!(p_.std_dev_m >= 0.0) || !(p_.resolution_m >= 0.0)) {
      throw std::invalid_argument("MeasurementNoise: noise and resolution must be >= 0");
    }
  }

  bool active() const { return p_.std_dev_m > 0.0 || p_.resolution_m > 0.0; }

  // One measurement of the true value; draws from the generator only when noisy.
  double measure(double true_value) {
    double y = true_value;
    if (p_.std_dev_m > 0.0) y += p_.std_dev_m * gaussian();
    if (p_.resolution_m > 0.0) y = p_.resolution_m * std::round(y / p_.resolution_m);
    return y;
  }

 private:
  double gaussian() {
    constexpr double kTwoPi = 6.283185307179586476925286766559;
    constexpr double kScale = 1.0 / 18446744073709551616.0;  // 2^-64
    const double u1 = (static_cast<double>(rng_()) + 0.5) * kScale;
    const double u2 = (static_cast<double>(rng_()) + 0.5) * kScale;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  }

  MeasurementNoiseParameters p_;
  std::mt19937_64 rng_;
};

}  // namespace iterum::plant
