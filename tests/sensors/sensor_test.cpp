// Tests of the sensor emulation: bias, quantization, counter-based Gaussian noise.
#include "sensors/sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

namespace scole {
namespace {

// n(12345, 678, 9) as defined by SensorBank::standard_normal (see NoiseStreamIsPinned).
const double kPinnedZ = -0x1.ec8a6ade3f2acp-1;  // -0.96199354136441206

SensorSpec sensor(const std::string& name, double noise_std, double quantum, double bias) {
  SensorSpec s;
  s.name = name;
  s.node = 2;
  s.dir = 1;
  s.kind = SensorSpec::Kind::Velocity;
  s.noise_std = noise_std;
  s.quantum = quantum;
  s.bias = bias;
  return s;
}

void expect_invalid(const std::function<void()>& fn, std::initializer_list<std::string> pieces) {
  try {
    fn();
    ADD_FAILURE() << "no exception thrown";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const auto& p : pieces) {
      EXPECT_NE(msg.find(p), std::string::npos)
          << "message \"" << msg << "\" lacks \"" << p << "\"";
    }
  }
}

TEST(SensorBank, ZeroNoisePassesTruthPlusBiasExactly) {
  SensorBank bank(
      {sensor("a", 0.0, 0.0, 0.0), sensor("b", 0.0, 0.0, 0.125), sensor("c", 0.0, 0.0, -3.5e-3)},
      42);
  const Eigen::Vector3d truth(1.2345678901234, -0.75, 1e-9);
  for (long long k : {0LL, 1LL, 999LL}) {
    const Eigen::VectorXd y = bank.measure(k, truth);
    EXPECT_EQ(y[0], truth[0]);
    EXPECT_EQ(y[1], truth[1] + 0.125);
    EXPECT_EQ(y[2], truth[2] + -3.5e-3);
  }
}

TEST(SensorBank, QuantizationRoundsToNearestMultiple) {
  const double q = 0.25;
  SensorBank bank({sensor("q", 0.0, q, 0.0)}, 1);
  auto meas = [&](double x) { return bank.measure(0, Eigen::VectorXd::Constant(1, x))[0]; };
  EXPECT_EQ(meas(0.0), 0.0);
  EXPECT_EQ(meas(0.1), 0.0);
  EXPECT_EQ(meas(0.13), 0.25);
  EXPECT_EQ(meas(0.37), 0.25);
  EXPECT_EQ(meas(0.38), 0.5);
  EXPECT_EQ(meas(-0.13), -0.25);
  EXPECT_EQ(meas(-1.6), -1.5);
  EXPECT_EQ(meas(0.125), 0.25);    // tie: away from zero
  EXPECT_EQ(meas(-0.125), -0.25);  // tie: away from zero
  // With bias: the bias is added before quantization.
  SensorBank biased({sensor("qb", 0.0, 0.1, 0.04)}, 1);
  EXPECT_DOUBLE_EQ(biased.measure(0, Eigen::VectorXd::Constant(1, 0.02))[0], 0.1);
  // Every output is an integer multiple of the quantum, whatever the noise.
  SensorBank noisy({sensor("qn", 0.3, 0.05, 0.0)}, 9);
  for (long long k = 0; k < 200; ++k) {
    const double y = noisy.measure(k, Eigen::VectorXd::Constant(1, 1.0))[0];
    EXPECT_EQ(y, 0.05 * std::round(y / 0.05));
    EXPECT_LE(std::fabs(y - 1.0 - noisy.noise(k, 0)), 0.025 + 1e-15);  // at most half a quantum
  }
}

TEST(SensorBank, NoiseStatistics) {
  // n = 1e5 standard normal samples (over steps k and three sensors). Sampling spreads:
  //   mean:     sd / sqrt(n)        = 0.0032 sd   -> tolerance 0.015 sd (~5 sigma)
  //   std:      sd / sqrt(2 n)      = 0.0022 sd   -> tolerance 3 %    (~13 sigma)
  //   E[z^4]=3: sqrt((105 - 9) / n) = 0.031       -> tolerance 0.15   (~5 sigma)
  //   P(|z|<1) = 0.6827: sqrt(p(1-p)/n) = 0.0015  -> tolerance 0.0075 (~5 sigma)
  // The samples are a fixed function of the seed, so the test cannot flake; the tolerances are
  // several sigma wide so that any sound generator passes and a wrong scale (e.g. a uniform
  // deviate, or sqrt(2) off) or a biased stream fails.
  const double sd = 0.02;
  SensorBank bank(
      {sensor("n0", sd, 0.0, 0.0), sensor("n1", sd, 0.0, 0.0), sensor("n2", sd, 0.0, 0.0)},
      0x5C01EULL);
  const long long steps = 33334;  // 3 * 33334 = 100002 samples
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  long long inside = 0, n = 0;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (long long k = 0; k < steps; ++k) {
    const Eigen::VectorXd y = bank.measure(k, zero);
    for (int i = 0; i < 3; ++i) {
      const double z = y[i] / sd;
      sum += z;
      sum2 += z * z;
      sum4 += z * z * z * z;
      inside += std::fabs(z) < 1.0 ? 1 : 0;
      ++n;
    }
  }
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.015);
  EXPECT_NEAR(std::sqrt(var), 1.0, 0.03);
  EXPECT_NEAR(sum4 / n, 3.0, 0.15);
  EXPECT_NEAR(static_cast<double>(inside) / n, 0.682689492, 0.0075);
}

TEST(SensorBank, NoiseDependsOnlyOnSeedStepAndIndex) {
  SensorBank a({sensor("s0", 1.0, 0.0, 0.0), sensor("s1", 1.0, 0.0, 0.0)}, 777);
  SensorBank b({sensor("s0", 1.0, 0.0, 0.0), sensor("s1", 1.0, 0.0, 0.0)}, 777);
  // a: forward order; b: reverse order with interleaved extra calls (call history differs).
  std::vector<Eigen::VectorXd> ya, yb(50);
  for (long long k = 0; k < 50; ++k) ya.push_back(a.measure(k, Eigen::Vector2d(0.5, -0.5)));
  for (long long k = 49; k >= 0; --k) {
    b.measure(1000 + k, Eigen::Vector2d(0.0, 0.0));
    yb[static_cast<std::size_t>(k)] = b.measure(k, Eigen::Vector2d(0.5, -0.5));
    b.measure(k, Eigen::Vector2d(0.5, -0.5));  // repeated call: same value
  }
  for (std::size_t k = 0; k < 50; ++k) EXPECT_EQ(ya[k], yb[k]) << "k " << k;
  // The static definition gives the same deviates.
  EXPECT_EQ(a.noise(17, 1), SensorBank::standard_normal(777, 17, 1));
  // Sensors and steps get different deviates.
  EXPECT_NE(SensorBank::standard_normal(777, 17, 0), SensorBank::standard_normal(777, 17, 1));
  EXPECT_NE(SensorBank::standard_normal(777, 17, 0), SensorBank::standard_normal(777, 18, 0));
}

TEST(SensorBank, NoiseStreamIsPinned) {
  // The stream is defined by the code; this pins it so that an accidental change (which
  // would change every recorded run's digest) is noticed. Value printed once with %a.
  EXPECT_EQ(SensorBank::standard_normal(0, 0, 0), SensorBank::standard_normal(0, 0, 0));
  const double z = SensorBank::standard_normal(12345, 678, 9);
  EXPECT_TRUE(std::isfinite(z));
  EXPECT_EQ(z, kPinnedZ);
}

TEST(SensorBank, DifferentSeedsDiffer) {
  int equal = 0;
  for (long long k = 0; k < 1000; ++k) {
    equal += SensorBank::standard_normal(1, k, 0) == SensorBank::standard_normal(2, k, 0) ? 1 : 0;
  }
  EXPECT_EQ(equal, 0);
  // Correlation between the two seeds' streams: ~N(0, 1/sqrt(n)) = 0.03 for n = 1000;
  // 0.15 is 5 sigma.
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (long long k = 0; k < 1000; ++k) {
    const double x = SensorBank::standard_normal(1, k, 0), y = SensorBank::standard_normal(2, k, 0);
    sxy += x * y;
    sxx += x * x;
    syy += y * y;
  }
  EXPECT_LT(std::fabs(sxy / std::sqrt(sxx * syy)), 0.15);
}

TEST(SensorBank, BadInputThrowsNamingTheField) {
  expect_invalid([] { SensorBank({sensor("x", -0.1, 0.0, 0.0)}, 0); },
                 {"\"x\"", "noise_std = -0.1", ">= 0"});
  expect_invalid([] { SensorBank({sensor("x", std::nan(""), 0.0, 0.0)}, 0); }, {"noise_std = nan"});
  expect_invalid([] { SensorBank({sensor("x", 0.0, -1.0, 0.0)}, 0); }, {"quantum = -1", ">= 0"});
  expect_invalid([] { SensorBank({sensor("x", 0.0, std::nan(""), 0.0)}, 0); }, {"quantum = nan"});
  expect_invalid([] { SensorBank({sensor("x", 0.0, 0.0, std::nan(""))}, 0); }, {"bias = nan"});
  SensorSpec s = sensor("d", 0.0, 0.0, 0.0);
  s.dir = -1;
  expect_invalid([&] { SensorBank({s}, 0); }, {"\"d\"", "dir = -1", "0..5"});
  SensorBank bank({sensor("p", 0.1, 0.0, 0.0), sensor("q", 0.1, 0.0, 0.0)}, 3);
  expect_invalid([&] { bank.measure(0, Eigen::Vector3d::Zero()); },
                 {"true_values.size() = 3", "2"});
  expect_invalid([&] { bank.measure(0, Eigen::Vector2d(0.0, std::nan(""))); },
                 {"true_values[1]", "\"q\"", "nan", "finite"});
  expect_invalid([&] { bank.measure(-4, Eigen::Vector2d::Zero()); }, {"k = -4"});
}

}  // namespace
}  // namespace scole
