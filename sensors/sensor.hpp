// Sensor emulation of the SCOLE co-simulation: bias, Gaussian noise, quantization.
//
// Inputs and outputs (one call of SensorBank::measure per lock-step k):
//   in   k            step index, integer, >= 0
//   in   true_values  true value per sensor (the plant supplies them), entry i for specs()[i]:
//                     Displacement ft (dir 0..2) or rad (dir 3..5),
//                     Velocity ft/s or rad/s, Acceleration ft/s^2 or rad/s^2
//   out  measurement  y_i = quantize_i(true_i + bias_i + noise_std_i * n(seed, k, i)),
//                     same units as the truth
//
// Each sensor reads one finite-element node `node` in one DOF `dir`
// (0..5 = x, y, z, rx, ry, rz of the x0y0z0 frame). Nothing here knows about DDS.
//
// Conventions decided here:
//   * The noise is counter-based: n(seed, k, i) is a deterministic function of (seed, k, i)
//     alone (see standard_normal), never of the call history, so a sensor process that
//     restarts, skips steps or runs on another machine gives the same numbers. Note that i
//     is the sensor's position in the bank: reordering the specs reorders the noise.
//   * n is a standard normal drawn by the Marsaglia polar method from a splitmix64 stream
//     whose start is a hash of (seed, k, i). It uses only +, *, /, sqrt (exact in IEEE 754)
//     and std::log (glibc's, faithful); bit equality across different libm's is not promised.
//   * quantize(x) = quantum * round(x / quantum), ties away from zero; quantum = 0: none.
//   * measure() is const and keeps no state.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

namespace scole {

struct SensorSpec {
  enum class Kind { Displacement, Velocity, Acceleration };

  std::string name;
  int node = 0;  // finite-element node index, >= 0
  int dir = 0;   // 0..5 = x, y, z, rx, ry, rz
  Kind kind = Kind::Displacement;
  double noise_std = 0.0;  // standard deviation of the additive noise, units of the truth, >= 0
  double quantum = 0.0;    // quantization step, units of the truth, >= 0 (0 = none)
  double bias = 0.0;       // constant offset, units of the truth, finite
};

class SensorBank {
 public:
  // Validates every spec; throws std::invalid_argument naming the sensor and field.
  SensorBank(std::vector<SensorSpec> specs, std::uint64_t seed);

  int size() const { return static_cast<int>(specs_.size()); }
  const std::vector<SensorSpec>& specs() const { return specs_; }
  std::uint64_t seed() const { return seed_; }

  // Measurement at step k. Throws on k < 0, wrong length or non-finite truth.
  Eigen::VectorXd measure(long long k, const Eigen::VectorXd& true_values) const;

  // Noise added to sensor i at step k (units of the truth): noise_std_i * n(seed, k, i).
  double noise(long long k, int i) const;

  // The standard normal deviate n(seed, k, i); the definition of the noise stream.
  static double standard_normal(std::uint64_t seed, long long k, int i);

  // quantum * round(x / quantum), ties away from zero; x when quantum == 0.
  static double quantize(double x, double quantum);

 private:
  std::vector<SensorSpec> specs_;
  std::uint64_t seed_;
};

}  // namespace scole
