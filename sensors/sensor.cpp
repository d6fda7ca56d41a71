#include "sensors/sensor.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "common/text/number.hpp"

namespace scole {
namespace {

[[noreturn]] void bad(const std::string& field, const std::string& value,
                      const std::string& expected) {
  throw std::invalid_argument(field + " = " + value + "; expected " + expected);
}

std::string who(const SensorSpec& s, std::size_t i) {
  return "sensor \"" + s.name + "\" (index " + std::to_string(i) + ")";
}

void validate_spec(const SensorSpec& s, std::size_t i) {
  const std::string w = who(s, i) + ": ";
  if (s.node < 0) bad(w + "node", std::to_string(s.node), ">= 0");
  if (s.dir < 0 || s.dir > 5) bad(w + "dir", std::to_string(s.dir), "0..5 (x, y, z, rx, ry, rz)");
  if (s.kind != SensorSpec::Kind::Displacement && s.kind != SensorSpec::Kind::Velocity &&
      s.kind != SensorSpec::Kind::Acceleration) {
    bad(w + "kind", std::to_string(static_cast<int>(s.kind)),
        "Displacement, Velocity or Acceleration");
  }
  if (!(s.noise_std >= 0.0) || !std::isfinite(s.noise_std)) {
    bad(w + "noise_std", num(s.noise_std), "a finite number >= 0");
  }
  if (!(s.quantum >= 0.0) || !std::isfinite(s.quantum)) {
    bad(w + "quantum", num(s.quantum), "a finite number >= 0 (0 = no quantization)");
  }
  if (!std::isfinite(s.bias)) bad(w + "bias", num(s.bias), "a finite number");
}

constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ULL;

// splitmix64 output function (Steele, Lea & Flood 2014; Vigna's reference constants).
std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// One splitmix64 step: advance the Weyl state, return the mixed value.
std::uint64_t splitmix64_next(std::uint64_t& state) {
  state += kGolden;
  return mix64(state);
}

// Uniform on [-1, 1) with 53 random bits: exactly representable, no rounding.
double uniform_pm1(std::uint64_t& state) {
  const std::uint64_t bits = splitmix64_next(state) >> 11;  // 53 bits
  return static_cast<double>(bits) * 0x1.0p-52 - 1.0;
}

}  // namespace

double SensorBank::standard_normal(std::uint64_t seed, long long k, int i) {
  // Start of the stream for (seed, k, i): chained hashing, each stage a bijection of its
  // input, so that for one seed different (k, i) start from unrelated states.
  std::uint64_t state = mix64(seed + kGolden);
  state = mix64(state ^ static_cast<std::uint64_t>(k)) + kGolden;
  state = mix64(state ^ static_cast<std::uint64_t>(static_cast<std::int64_t>(i)));
  // Marsaglia polar method: (u, v) uniform in the unit disc, then u sqrt(-2 ln s / s) is N(0,1).
  // Accepts with probability pi/4 per pair; the loop ends with probability 1.
  for (;;) {
    const double u = uniform_pm1(state);
    const double v = uniform_pm1(state);
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
  }
}

double SensorBank::quantize(double x, double quantum) {
  if (quantum == 0.0) return x;
  return quantum * std::round(x / quantum);
}

SensorBank::SensorBank(std::vector<SensorSpec> specs, std::uint64_t seed)
    : specs_(std::move(specs)), seed_(seed) {
  for (std::size_t i = 0; i < specs_.size(); ++i) validate_spec(specs_[i], i);
}

double SensorBank::noise(long long k, int i) const {
  if (k < 0) bad("k", std::to_string(k), "a step index >= 0");
  if (i < 0 || i >= size()) {
    bad("i", std::to_string(i), "a sensor index in 0.." + std::to_string(size() - 1));
  }
  const double sd = specs_[static_cast<std::size_t>(i)].noise_std;
  return sd == 0.0 ? 0.0 : sd * standard_normal(seed_, k, i);
}

Eigen::VectorXd SensorBank::measure(long long k, const Eigen::VectorXd& true_values) const {
  if (k < 0) bad("k", std::to_string(k), "a step index >= 0");
  if (true_values.size() != size()) {
    bad("true_values.size()", std::to_string(true_values.size()),
        std::to_string(size()) + " (one entry per sensor)");
  }
  Eigen::VectorXd y(size());
  for (int i = 0; i < size(); ++i) {
    const SensorSpec& s = specs_[static_cast<std::size_t>(i)];
    if (!std::isfinite(true_values[i])) {
      bad("true_values[" + std::to_string(i) + "] (" + who(s, static_cast<std::size_t>(i)) + ")",
          num(true_values[i]), "a finite number");
    }
    y[i] = quantize(true_values[i] + s.bias + noise(k, i), s.quantum);
  }
  return y;
}

}  // namespace scole
