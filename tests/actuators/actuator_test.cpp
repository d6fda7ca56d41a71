// Tests of the actuator dynamics (Eq. 27), saturation and failures.
#include "actuators/actuator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

namespace scole {
namespace {

ActuatorSpec lag(const std::string& name, double a, double b) {
  ActuatorSpec s;
  s.name = name;
  s.node = 1;
  s.dir = 1;
  s.a_per_s = a;
  s.b = b;
  return s;
}

// Expects fn to throw std::invalid_argument whose message contains every piece.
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

TEST(ActuatorBank, StepResponseEqualsClosedForm) {
  // Two lags: Sec. VII's a = -10, b = 1, and a = -3, b = 2, from nonzero initial forces.
  ActuatorBank bank({lag("p", -10.0, 1.0), lag("q", -3.0, 2.0)}, Eigen::Vector2d(0.3, -1.0));
  const Eigen::Vector2d Fc(2.0, 5.0);
  const double dt = 0.1;
  const ForceProfile p = bank.step(0, Fc, dt);
  const double a[2] = {-10.0, -3.0}, b[2] = {1.0, 2.0}, F0[2] = {0.3, -1.0};
  for (double tau : {0.0, 0.01, 0.025, 0.05, 0.0731, 0.1}) {
    const Eigen::VectorXd F = p.force_at(tau);
    for (int i = 0; i < 2; ++i) {
      // Reference: F(tau) = e^{a tau} F_k + (b/a)(e^{a tau} - 1) F_c, in long double so that
      // the reference itself is ~1e-19 accurate. The library evaluates the same expression in
      // double (a few roundings of ~1.1e-16 each), so 1e-14 relative is ample but would
      // catch any error in the formula.
      const long double e = std::exp(static_cast<long double>(a[i]) * tau);
      const long double ref =
          e * F0[i] + (static_cast<long double>(b[i]) / a[i]) * (e - 1.0L) * Fc[i];
      EXPECT_NEAR(F[i], static_cast<double>(ref), 1e-14 * std::fabs(static_cast<double>(ref)))
          << "actuator " << i << " tau " << tau;
    }
  }
  EXPECT_EQ(p.force_at(0.0), Eigen::Vector2d(0.3, -1.0));  // F(0) = F_k exactly
  // After step() the bank holds F(t_k + dt), bit for bit the profile's end value.
  EXPECT_EQ(bank.force(), p.force_end());
}

TEST(ActuatorBank, ConstantCommandConvergesToSteadyState) {
  // F_dot = a F + b F_c with F_c constant: F -> -(b/a) F_c. After n steps the transient is
  // |F_0 - F_ss| e^{a n dt}; with a = -10, dt = 0.1 and n = 100 that is e^{-100} ~ 4e-44,
  // so only rounding remains (a few ulp of F_ss).
  ActuatorBank bank({lag("p", -10.0, 1.0), lag("q", -4.0, 4.0)}, Eigen::Vector2d(1.0, -2.0));
  const Eigen::Vector2d Fc(3.0, -0.5);
  const double dt = 0.1;
  // Compare also with the closed form from t = 0 after a few steps: stepping the exact
  // solution is exact up to a few roundings per step (tolerance 1e-14 relative).
  for (long long k = 0; k < 5; ++k) bank.step(k, Fc, dt);
  const double t = 0.5;
  const double ref0 = std::exp(-10.0 * t) * 1.0 + (1.0 / -10.0) * (std::exp(-10.0 * t) - 1.0) * 3.0;
  const double ref1 = std::exp(-4.0 * t) * -2.0 + (4.0 / -4.0) * (std::exp(-4.0 * t) - 1.0) * -0.5;
  EXPECT_NEAR(bank.force()[0], ref0, 1e-14 * std::fabs(ref0));
  EXPECT_NEAR(bank.force()[1], ref1, 1e-14 * std::fabs(ref1));
  for (long long k = 5; k < 100; ++k) bank.step(k, Fc, dt);
  EXPECT_NEAR(bank.force()[0], 0.3, 1e-15 * 0.3);   // -(1/-10) * 3; ~4 ulp
  EXPECT_NEAR(bank.force()[1], -0.5, 1e-15 * 0.5);  // -(4/-4) * -0.5; ~4 ulp
}

TEST(ActuatorBank, IntegralMatchesQuadrature) {
  ActuatorBank bank({lag("p", -10.0, 1.0), lag("q", -3.0, 2.0)}, Eigen::Vector2d(0.7, -1.5));
  const double dt = 0.1;
  const ForceProfile p = bank.step(4, Eigen::Vector2d(-2.0, 1.25), dt);
  // Composite Simpson with N = 2000 panels (h = 5e-5 s). Its error is
  // dt h^4 max|F''''| / 180 with F'''' = a^4 (F_k + b F_c / a) e^{a tau}: at most
  // 0.1 * 6.25e-18 * 1e4 * 1 / 180 ~ 3.5e-17. Rounding in the 2001-term sum is at most
  // ~2000 eps |J| ~ 4e-13 |J| (typically far less); 1e-12 relative covers both.
  const int N = 2000;
  const double h = dt / N;
  Eigen::Vector2d sum = p.force_at(0.0) + p.force_at(dt);
  for (int j = 1; j < N; ++j) sum += (j % 2 ? 4.0 : 2.0) * p.force_at(j * h);
  const Eigen::Vector2d simpson = sum * (h / 3.0);
  const Eigen::VectorXd J = p.integral();
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(J[i], simpson[i], 1e-12 * std::fabs(simpson[i]));
  EXPECT_EQ(p.integral(0.0), Eigen::Vector2d::Zero());
  // Half interval too (the same bound holds).
  Eigen::Vector2d s2 = p.force_at(0.0) + p.force_at(dt / 2);
  for (int j = 1; j < N; ++j) s2 += (j % 2 ? 4.0 : 2.0) * p.force_at(j * h / 2);
  const Eigen::Vector2d simpson2 = s2 * (h / 6.0);
  const Eigen::VectorXd J2 = p.integral(dt / 2);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(J2[i], simpson2[i], 1e-12 * std::fabs(simpson2[i]));
}

TEST(ActuatorBank, IntegralAccurateForSmallDecayRate) {
  // |a tau| tiny: the direct (e^x - 1 - x)/x^2 would cancel catastrophically; the library uses
  // its series. Reference: the Taylor forms phi1(x) = 1 + x/2 + x^2/6, phi2(x) = 1/2 + x/6 +
  // x^2/24 with x = a tau = -3e-7, whose truncation error is O(x^3) ~ 3e-20 relative, so
  // J = F_k tau phi1(x) + b F_c tau^2 phi2(x) is known to rounding: 1e-15 absolute (~36 ulp
  // of J = 0.235) covers the library's few roundings.
  ActuatorBank bank({lag("slow", -3e-6, 1.0)}, Eigen::VectorXd::Constant(1, 2.0));
  const double dt = 0.1;
  const ForceProfile p = bank.step(0, Eigen::VectorXd::Constant(1, 7.0), dt);
  const double x = -3e-6 * dt;
  const double ref =
      2.0 * dt * (1.0 + x / 2 + x * x / 6) + 7.0 * dt * dt * (0.5 + x / 6 + x * x / 24);
  EXPECT_NEAR(p.integral()[0], ref, 1e-15);
  // F(dt) likewise: e^x F_k + b F_c tau phi1(x).
  const double Fref = std::exp(x) * 2.0 + 7.0 * dt * (1.0 + x / 2 + x * x / 6);
  EXPECT_NEAR(p.force_end()[0], Fref, 1e-15);
}

TEST(ActuatorBank, SaturationClipsCommand) {
  ActuatorSpec s1 = lag("s1", -10.0, 1.0);
  s1.saturation = 2.0;
  ActuatorSpec s2 = s1;
  s2.name = "s2";
  ActuatorSpec s3 = s1;
  s3.name = "s3";
  ActuatorSpec s4 = lag("free", -10.0, 1.0);  // saturation +inf
  ActuatorBank bank({s1, s2, s3, s4});
  const Eigen::Vector4d Fc(5.0, -7.0, 1.5, 1e9);
  EXPECT_EQ(bank.saturate(Fc), Eigen::Vector4d(2.0, -2.0, 1.5, 1e9));
  const ForceProfile p = bank.step(0, Fc, 0.1);
  EXPECT_EQ(p.Fc_applied, Eigen::Vector4d(2.0, -2.0, 1.5, 1e9));
}

TEST(ActuatorBank, IdealActuatorFollowsCommandInstantly) {
  ActuatorSpec s = lag("ideal", -10.0, 1.0);
  s.ideal = true;
  s.saturation = 3.0;
  ActuatorBank bank({s});
  const ForceProfile p = bank.step(0, Eigen::VectorXd::Constant(1, 2.5), 0.1);
  for (double tau : {0.0, 0.03, 0.1}) EXPECT_EQ(p.force_at(tau)[0], 2.5);
  EXPECT_DOUBLE_EQ(p.integral()[0], 0.25);  // 2.5 lbf * 0.1 s
  EXPECT_EQ(bank.force()[0], 2.5);
  bank.step(1, Eigen::VectorXd::Constant(1, -10.0), 0.1);  // saturated to -3
  EXPECT_EQ(bank.force()[0], -3.0);
}

TEST(ActuatorBank, DeadActuatorOutputsZeroFromFailStep) {
  ActuatorSpec s = lag("dead", -10.0, 1.0);
  s.failure = ActuatorSpec::Failure::Dead;
  s.fail_step = 3;
  ActuatorBank bank({s, lag("healthy", -10.0, 1.0)});
  const Eigen::Vector2d Fc(4.0, 4.0);
  for (long long k = 0; k < 3; ++k) bank.step(k, Fc, 0.1);
  EXPECT_GT(bank.force()[0], 0.0);
  EXPECT_EQ(bank.force()[0], bank.force()[1]);  // identical until the failure
  for (long long k = 3; k < 6; ++k) {
    const ForceProfile p = bank.step(k, Fc, 0.1);
    EXPECT_EQ(p.force_at(0.0)[0], 0.0);
    EXPECT_EQ(p.force_at(0.05)[0], 0.0);
    EXPECT_EQ(p.integral()[0], 0.0);
    EXPECT_GT(p.force_at(0.05)[1], 0.0);
  }
  EXPECT_EQ(bank.force()[0], 0.0);
}

TEST(ActuatorBank, StuckActuatorFreezesItsOutput) {
  ActuatorSpec s = lag("stuck", -10.0, 1.0);
  s.failure = ActuatorSpec::Failure::Stuck;
  s.fail_step = 3;
  ActuatorBank bank({s});
  for (long long k = 0; k < 3; ++k) bank.step(k, Eigen::VectorXd::Constant(1, 4.0), 0.1);
  const double frozen = bank.force()[0];  // F(t_3)
  EXPECT_GT(frozen, 0.0);
  for (long long k = 3; k < 8; ++k) {
    const ForceProfile p = bank.step(k, Eigen::VectorXd::Constant(1, -9.0), 0.1);
    EXPECT_EQ(p.force_at(0.0)[0], frozen);
    EXPECT_EQ(p.force_at(0.07)[0], frozen);
    EXPECT_DOUBLE_EQ(p.integral()[0], frozen * 0.1);
  }
  EXPECT_EQ(bank.force()[0], frozen);
}

TEST(ActuatorBank, FailureNeverWithFailStepMinusOne) {
  ActuatorSpec s = lag("never", -10.0, 1.0);
  s.failure = ActuatorSpec::Failure::Dead;
  s.fail_step = -1;
  ActuatorBank bank({s});
  bank.step(100, Eigen::VectorXd::Constant(1, 1.0), 0.1);
  EXPECT_GT(bank.force()[0], 0.0);
}

TEST(ActuatorBank, BadSpecThrowsNamingTheField) {
  expect_invalid([] { ActuatorBank({lag("x", 0.0, 1.0)}); }, {"\"x\"", "a_per_s", "= 0", "< 0"});
  expect_invalid([] { ActuatorBank({lag("x", 0.5, 1.0)}); }, {"a_per_s", "0.5", "< 0"});
  expect_invalid([] { ActuatorBank({lag("x", std::nan(""), 1.0)}); }, {"a_per_s", "nan"});
  expect_invalid([] { ActuatorBank({lag("x", -10.0, 0.0)}); }, {"b = 0", "!= 0"});
  expect_invalid([] { ActuatorBank({lag("x", -10.0, std::nan(""))}); }, {"b = nan"});
  ActuatorSpec s = lag("y", -10.0, 1.0);
  s.saturation = 0.0;
  expect_invalid([&] { ActuatorBank({s}); }, {"\"y\"", "saturation", "> 0"});
  s.saturation = std::nan("");
  expect_invalid([&] { ActuatorBank({s}); }, {"saturation = nan"});
  s = lag("z", -10.0, 1.0);
  s.dir = 6;
  expect_invalid([&] { ActuatorBank({s}); }, {"dir = 6", "0..5"});
  s.dir = 0;
  s.node = -2;
  expect_invalid([&] { ActuatorBank({s}); }, {"node = -2"});
  s.node = 0;
  s.fail_step = -5;
  expect_invalid([&] { ActuatorBank({s}); }, {"fail_step = -5"});
  expect_invalid([] { ActuatorBank({lag("x", -10.0, 1.0)}, Eigen::Vector2d(0.0, 0.0)); },
                 {"F.size() = 2", "1"});
}

TEST(ActuatorBank, BadStepInputThrowsNamingTheField) {
  ActuatorBank bank({lag("p", -10.0, 1.0), lag("q", -10.0, 1.0)});
  expect_invalid([&] { bank.step(0, Eigen::Vector2d(1.0, 1.0), 0.0); }, {"dt_s = 0", "> 0"});
  expect_invalid([&] { bank.step(0, Eigen::Vector2d(1.0, 1.0), -0.1); }, {"dt_s = -0.1"});
  expect_invalid([&] { bank.step(0, Eigen::Vector2d(1.0, 1.0), std::nan("")); }, {"dt_s = nan"});
  expect_invalid([&] { bank.step(0, Eigen::Vector3d(1.0, 1.0, 1.0), 0.1); },
                 {"Fc.size() = 3", "2"});
  expect_invalid([&] { bank.step(0, Eigen::Vector2d(1.0, std::nan("")), 0.1); },
                 {"Fc[1]", "\"q\"", "nan", "finite"});
  expect_invalid([&] { bank.step(-1, Eigen::Vector2d(1.0, 1.0), 0.1); }, {"k = -1"});
  expect_invalid([&] { bank.saturate(Eigen::VectorXd::Zero(5)); }, {"Fc.size() = 5"});
  const ForceProfile p = bank.step(0, Eigen::Vector2d(1.0, 1.0), 0.1);
  expect_invalid([&] { p.force_at(std::nan("")); }, {"tau_s = nan"});
  ForceProfile broken = p;
  broken.b.resize(1);
  expect_invalid([&] { broken.force_at(0.0); }, {"ForceProfile.b.size() = 1"});
  broken = p;
  broken.a_per_s[0] = 1.0;
  expect_invalid([&] { broken.validate(); }, {"ForceProfile.a_per_s[0] = 1", "<= 0"});
  EXPECT_NO_THROW(p.validate());
}

TEST(ActuatorBank, RunsAreBitIdentical) {
  auto run = [] {
    ActuatorBank bank({lag("p", -10.0, 1.0), lag("q", -7.5, 0.3)});
    Eigen::VectorXd acc = Eigen::VectorXd::Zero(2);
    for (long long k = 0; k < 50; ++k) {
      const ForceProfile p =
          bank.step(k, Eigen::Vector2d(std::sin(0.3 * k), std::cos(0.2 * k)), 0.1);
      acc += p.integral();
    }
    return std::make_pair(bank.force(), acc);
  };
  const auto r1 = run();
  const auto r2 = run();
  EXPECT_EQ(r1.first, r2.first);
  EXPECT_EQ(r1.second, r2.second);
}

}  // namespace
}  // namespace scole
