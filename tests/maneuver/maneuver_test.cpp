// Tests of the minimum-time rigid-body maneuver (Sec. IV, Fig. 3) and of the Eq. (22)
// maneuver force distribution.
#include "maneuver/maneuver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

namespace scole {
namespace {

const double kPi = 3.14159265358979323846;
const double kDeg = kPi / 180.0;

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

// The Fig. 3a case: 30 deg roll about x0 at M_max = 20 ft-lbf; I = 76 slug ft^2 (a roll
// inertia that keeps the 180 deg, 60 ft-lbf roll under 4 s, as the design asks).
ManeuverSpec roll30(Switching sw, double dt) {
  ManeuverSpec s;
  s.axis = Eigen::Vector3d::UnitX();
  s.theta_f_rad = 30.0 * kDeg;
  s.I_axis_slugft2 = 76.0;
  s.M_max_ftlb = 20.0;
  s.switching = sw;
  s.dt_s = dt;
  return s;
}

TEST(Maneuver, ContinuousBangBangClosedForm) {
  const ManeuverSpec s = roll30(Switching::Continuous, 0.0);
  const Maneuver m(s);
  const double I = 76.0, M = 20.0, th = 30.0 * kDeg;
  const double T = 2.0 * std::sqrt(th * I / M);  // 2.8211 s
  EXPECT_NEAR(m.duration(), T, 1e-12 * T);
  EXPECT_EQ(m.theta(T), th);
  EXPECT_EQ(m.theta_dot(T), 0.0);
  EXPECT_EQ(m.theta(T + 5.0), th);
  EXPECT_EQ(m.moment(T + 0.1), 0.0);
  // Mid-maneuver: half the angle, peak rate alpha T / 2.
  const double alpha = M / I;
  EXPECT_NEAR(m.theta(T / 2), th / 2, 1e-14);
  EXPECT_NEAR(m.theta_dot(T / 2), alpha * T / 2, 1e-14);
  // Closed form on both arcs (values ~0.5 rad: 1e-14 is tens of ulp).
  for (double t : {0.1, 0.7, 1.3}) {
    EXPECT_NEAR(m.theta(t), 0.5 * alpha * t * t, 1e-14);
    EXPECT_NEAR(m.theta_dot(t), alpha * t, 1e-14);
    EXPECT_EQ(m.theta_ddot(t), alpha);
    EXPECT_EQ(m.moment(t), 20.0);
  }
  for (double t : {1.5, 2.0, 2.8}) {
    EXPECT_NEAR(m.theta(t), th - 0.5 * alpha * (T - t) * (T - t), 1e-14);
    EXPECT_NEAR(m.theta_dot(t), alpha * (T - t), 1e-14);
    EXPECT_EQ(m.theta_ddot(t), -alpha);
    EXPECT_EQ(m.moment(t), -20.0);
  }
  EXPECT_EQ(m.moment_vector(0.5), Eigen::Vector3d(20.0, 0.0, 0.0));
  EXPECT_EQ(m.theta(-1.0), 0.0);
  EXPECT_EQ(m.moment(-1.0), 0.0);
  EXPECT_EQ(m.final_error_rad(), 0.0);
}

TEST(Maneuver, ContinuousDurationFormulaOverCases) {
  // Fig. 3b, c: 180 deg at 20 and 60 ft-lbf.
  for (double M : {20.0, 60.0}) {
    ManeuverSpec s = roll30(Switching::Continuous, 0.0);
    s.theta_f_rad = kPi;
    s.M_max_ftlb = M;
    const Maneuver m(s);
    const double T = 2.0 * std::sqrt(kPi * 76.0 / M);
    EXPECT_NEAR(m.duration(), T, 1e-12 * T);
    EXPECT_EQ(m.theta(m.duration()), kPi);
    EXPECT_EQ(m.theta_dot(m.duration()), 0.0);
  }
  ManeuverSpec s = roll30(Switching::Continuous, 0.0);
  s.theta_f_rad = kPi;
  s.M_max_ftlb = 60.0;
  EXPECT_LT(Maneuver(s).duration(), 4.0);  // 3.99 s: the design's "under 4 s"
}

TEST(Maneuver, DiscreteSwitchingOvershootsWithinDerivedBound) {
  const double dt = 0.1;
  const Maneuver m(roll30(Switching::Discrete, dt));
  const double I = 76.0, M = 20.0, th = 30.0 * kDeg, alpha = M / I;
  const double T = 2.0 * std::sqrt(th * I / M);  // 2.82113 s; T/2 = 1.41056 s
  // The switching curve is reached at T/2 = 1.4106 s, between samples 14 and 15: K1 = 15.
  EXPECT_EQ(m.switch_step(), 15);
  EXPECT_EQ(m.end_step(), 30);
  EXPECT_DOUBLE_EQ(m.duration(), 3.0);
  // The rule itself, on the sampled states: inside the curve at 14, on/past it at 15.
  auto curve_gap = [&](double t) {
    const double w = m.theta_dot(t), x = m.theta(t);
    return w * w - 2.0 * alpha * (th - x);
  };
  EXPECT_LT(curve_gap(1.4), 0.0);
  EXPECT_GE(curve_gap(1.5), 0.0);
  // Final state: at rest at theta_end = alpha (K1 dt)^2 = (20/76) 2.25 = 0.592105 rad
  // (33.93 deg); overshoot e = alpha ((K1 dt)^2 - (T/2)^2) = 0.068506 rad (3.93 deg),
  // within 0 < e < alpha dt (T + dt) = 0.076872 rad.
  const double e = m.final_error_rad();
  EXPECT_NEAR(m.theta_end_rad(), alpha * 1.5 * 1.5, 1e-15);
  EXPECT_NEAR(e, alpha * (2.25 - T * T / 4), 1e-14);
  EXPECT_GT(e, 0.0);
  EXPECT_LT(e, alpha * dt * (T + dt));
  EXPECT_EQ(m.theta_dot(3.0), 0.0);
  EXPECT_EQ(m.theta(3.0), m.theta_end_rad());
  EXPECT_EQ(m.theta(10.0), m.theta_end_rad());
  // Held moment: +20 for k < 15, -20 for 15 <= k < 30, then 0; moment(t_k) agrees.
  for (long long k = 0; k < 40; ++k) {
    const double want = k < 15 ? 20.0 : (k < 30 ? -20.0 : 0.0);
    EXPECT_EQ(m.moment_at_step(k), want) << "k " << k;
    EXPECT_EQ(m.moment(static_cast<double>(k) * dt), want) << "k " << k;
    EXPECT_EQ(m.moment(static_cast<double>(k) * dt + 0.5 * dt), want) << "k " << k;
  }
  // The trajectory is the exact response to the held moment: per sample,
  // theta_{k+1} = theta_k + theta_dot_k dt + (M_k / I) dt^2 / 2 and
  // theta_dot_{k+1} = theta_dot_k + (M_k / I) dt (values < 1 rad: 1e-14 covers rounding).
  for (long long k = 0; k < 35; ++k) {
    const double t0 = static_cast<double>(k) * dt, t1 = static_cast<double>(k + 1) * dt;
    const double acc = m.moment_at_step(k) / I;
    EXPECT_NEAR(m.theta(t1), m.theta(t0) + m.theta_dot(t0) * dt + 0.5 * acc * dt * dt, 1e-14);
    EXPECT_NEAR(m.theta_dot(t1), m.theta_dot(t0) + acc * dt, 1e-14);
  }
}

TEST(Maneuver, DiscreteTendsToContinuousAsDtShrinks) {
  const Maneuver c(roll30(Switching::Continuous, 0.0));
  const double alpha = 20.0 / 76.0, T = c.duration();
  double prev_bound = 1e9;
  for (double dt : {0.1, 0.03, 0.01, 1e-3, 1e-4}) {
    const Maneuver d(roll30(Switching::Discrete, dt));
    const double bound = alpha * dt * (T + dt);  // derived in maneuver.hpp
    EXPECT_GE(d.final_error_rad(), 0.0) << "dt " << dt;
    EXPECT_LT(d.final_error_rad(), bound) << "dt " << dt;
    EXPECT_GE(d.duration(), T) << "dt " << dt;
    EXPECT_LT(d.duration(), T + 2.0 * dt) << "dt " << dt;
    // theta_d - theta_c is nondecreasing in t from 0 to the final error (theta_dot_d >=
    // theta_dot_c throughout), so the final error bounds it everywhere; 1e-14 for rounding.
    double sup = 0.0;
    for (int j = 0; j <= 400; ++j) {
      const double t = (T + 2.0 * dt) * j / 400.0;
      const double diff = d.theta(t) - c.theta(t);
      EXPECT_GE(diff, -1e-14) << "dt " << dt << " t " << t;
      sup = std::max(sup, diff);
    }
    EXPECT_LE(sup, d.final_error_rad() + 1e-14) << "dt " << dt;
    EXPECT_LT(bound, prev_bound);
    prev_bound = bound;
  }
  // At dt = 1e-4 s the overshoot is below alpha dt (T + dt) = 7.4e-5 rad.
  EXPECT_LT(Maneuver(roll30(Switching::Discrete, 1e-4)).final_error_rad(), 7.5e-5);
}

TEST(Maneuver, NegativeAngleMirrors) {
  ManeuverSpec s = roll30(Switching::Discrete, 0.1);
  const Maneuver p(s);
  s.theta_f_rad = -s.theta_f_rad;
  const Maneuver n(s);
  EXPECT_EQ(n.duration(), p.duration());
  for (double t : {0.05, 1.2, 1.55, 2.9, 4.0}) {
    EXPECT_EQ(n.theta(t), -p.theta(t));
    EXPECT_EQ(n.theta_dot(t), -p.theta_dot(t));
    EXPECT_EQ(n.moment(t), -p.moment(t));
  }
  EXPECT_EQ(n.final_error_rad(), -p.final_error_rad());
}

TEST(Maneuver, NonUnitAxisIsNormalized) {
  ManeuverSpec s = roll30(Switching::Continuous, 0.0);
  s.axis = Eigen::Vector3d(0.0, 3.0, 4.0);
  const Maneuver m(s);
  EXPECT_NEAR((m.axis() - Eigen::Vector3d(0.0, 0.6, 0.8)).norm(), 0.0, 1e-16);
  EXPECT_NEAR((m.moment_vector(0.1) - Eigen::Vector3d(0.0, 12.0, 16.0)).norm(), 0.0, 1e-14);
}

TEST(Maneuver, RestManeuverIsAllZero) {
  for (const Maneuver& m : {Maneuver::rest(), Maneuver([] {
                              ManeuverSpec s = roll30(Switching::Discrete, 0.1);
                              s.theta_f_rad = 0.0;
                              return s;
                            }()),
                            Maneuver([] {
                              ManeuverSpec s = roll30(Switching::Continuous, 0.0);
                              s.theta_f_rad = 0.0;
                              return s;
                            }())}) {
    EXPECT_EQ(m.duration(), 0.0);
    for (double t : {-1.0, 0.0, 0.3, 10.0}) {
      EXPECT_EQ(m.moment(t), 0.0);
      EXPECT_EQ(m.theta(t), 0.0);
      EXPECT_EQ(m.theta_dot(t), 0.0);
      EXPECT_EQ(m.theta_ddot(t), 0.0);
    }
  }
  ManeuverSpec s = roll30(Switching::Discrete, 0.1);
  s.theta_f_rad = 0.0;
  EXPECT_EQ(Maneuver(s).moment_at_step(0), 0.0);
  EXPECT_EQ(Maneuver(s).end_step(), 0);
}

TEST(Maneuver, AxisInertia) {
  Eigen::Matrix3d I;
  I << 76.0, 2.0, -1.0, 2.0, 120.0, 0.5, -1.0, 0.5, 90.0;
  EXPECT_EQ(axis_inertia(I, Eigen::Vector3d::UnitX()), 76.0);
  // n = (1, 1, 0)/sqrt2: (76 + 120 + 2*2)/2 = 100.
  EXPECT_NEAR(axis_inertia(I, Eigen::Vector3d(5.0, 5.0, 0.0)), 100.0, 1e-13);
  expect_invalid([&] { axis_inertia(I, Eigen::Vector3d::Zero()); },
                 {"axis = (0, 0, 0)", "nonzero"});
}

TEST(Maneuver, BadSpecThrowsNamingTheField) {
  ManeuverSpec s = roll30(Switching::Discrete, 0.1);
  s.M_max_ftlb = 0.0;
  expect_invalid([&] { Maneuver m(s); }, {"M_max_ftlb = 0", "> 0"});
  s.M_max_ftlb = -5.0;
  expect_invalid([&] { Maneuver m(s); }, {"M_max_ftlb = -5"});
  s = roll30(Switching::Discrete, 0.1);
  s.axis = Eigen::Vector3d::Zero();
  expect_invalid([&] { Maneuver m(s); }, {"axis = (0, 0, 0)", "nonzero"});
  s = roll30(Switching::Discrete, 0.0);
  expect_invalid([&] { Maneuver m(s); }, {"dt_s = 0", "> 0", "Discrete"});
  s = roll30(Switching::Discrete, -0.1);
  expect_invalid([&] { Maneuver m(s); }, {"dt_s = -0.1"});
  s = roll30(Switching::Continuous, 0.0);  // dt unused in Continuous: fine
  EXPECT_NO_THROW(Maneuver m(s));
  s.theta_f_rad = std::nan("");
  expect_invalid([&] { Maneuver m(s); }, {"theta_f_rad = nan"});
  s = roll30(Switching::Continuous, 0.0);
  s.I_axis_slugft2 = std::nan("");
  expect_invalid([&] { Maneuver m(s); }, {"I_axis_slugft2 = nan"});
  s = roll30(Switching::Continuous, 0.0);
  s.M_max_ftlb = std::nan("");
  expect_invalid([&] { Maneuver m(s); }, {"M_max_ftlb = nan"});
  s = roll30(Switching::Continuous, 0.0);
  s.axis = Eigen::Vector3d(1.0, std::nan(""), 0.0);
  expect_invalid([&] { Maneuver m(s); }, {"axis = (1, nan, 0)"});
  const Maneuver c(roll30(Switching::Continuous, 0.0));
  expect_invalid([&] { c.moment_at_step(0); }, {"switching", "Discrete"});
  expect_invalid([&] { c.theta(std::nan("")); }, {"t_s = nan"});
  const Maneuver d(roll30(Switching::Discrete, 0.1));
  expect_invalid([&] { d.moment_at_step(-1); }, {"k = -1"});
}

// A small non-symmetric cloud of nodes with rotary inertia on two of them, shifted so that
// the positions are centre-of-mass relative.
struct Cloud {
  std::vector<Eigen::Vector3d> r;
  std::vector<double> m;
  std::vector<Eigen::Matrix3d> J;
  Eigen::Matrix3d I_cm;  // sum m (|r|^2 1 - r r^T) + sum J
};

Cloud make_cloud() {
  Cloud c;
  c.r = {{0.0, 0.0, 0.0}, {0.3, -1.2, 2.0}, {-0.7, 2.5, -4.0}, {1.1, 0.4, 10.0}, {-2.0, -1.0, 9.0}};
  c.m = {13.85, 0.4, 0.25, 0.6, 0.15};
  double mt = 0.0;
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < c.r.size(); ++i) {
    mt += c.m[i];
    s += c.m[i] * c.r[i];
  }
  const Eigen::Vector3d cm = s / mt;
  for (auto& r : c.r) r -= cm;
  Eigen::Matrix3d J0;
  J0 << 70.0, 1.5, -0.8, 1.5, 40.0, 0.3, -0.8, 0.3, 105.0;
  c.J = {J0, Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(), 0.02 * Eigen::Matrix3d::Identity(),
         Eigen::Matrix3d::Zero()};
  c.I_cm = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < c.r.size(); ++i) {
    const Eigen::Vector3d& r = c.r[i];
    c.I_cm += c.m[i] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()) + c.J[i];
  }
  return c;
}

TEST(ManeuverForces, Eq22ComponentsForRollAboutX) {
  // n = x0: F_x = 0, F_y = m (-z theta_ddot - y theta_dot^2), F_z = m (y theta_ddot -
  // z theta_dot^2) (Eq. 22b, c plus the centripetal part).
  const std::vector<Eigen::Vector3d> r = {{1.0, 2.0, 3.0}};
  const std::vector<double> m = {0.5};
  const double w = 0.4, a = 0.26;
  const auto L = maneuver_force_distribution(r, m, {}, Eigen::Vector3d::UnitX(), w, a);
  ASSERT_EQ(L.size(), 1u);
  EXPECT_EQ(L[0].force_lbf.x(), 0.0);
  EXPECT_NEAR(L[0].force_lbf.y(), 0.5 * (-3.0 * a - 2.0 * w * w), 1e-15);
  EXPECT_NEAR(L[0].force_lbf.z(), 0.5 * (2.0 * a - 3.0 * w * w), 1e-15);
  EXPECT_EQ(L[0].moment_ftlb, Eigen::Vector3d::Zero());  // no rotary inertia given
}

TEST(ManeuverForces, SumOfForcesIsTotalMassTimesCmAcceleration) {
  const Cloud c = make_cloud();
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  const double w = 0.37, a = -0.26;
  const auto L = maneuver_force_distribution(c.r, c.m, c.J, n, w, a);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& l : L) sum += l.force_lbf;
  // CM on the axis: its acceleration is 0; the tangential and centripetal terms cancel
  // because sum m_i r_i = 0. Individual forces are ~1 lbf: 1e-13 is rounding.
  EXPECT_LT(sum.norm(), 1e-13);
  // Positions not CM-relative (shifted by d): the sum is M_total times the rigid-body
  // acceleration of the point d: a = theta_ddot n x d - theta_dot^2 (d - (n.d) n).
  const Eigen::Vector3d d(0.5, 1.0, -2.0);
  std::vector<Eigen::Vector3d> rs = c.r;
  double mt = 0.0;
  for (std::size_t i = 0; i < rs.size(); ++i) {
    rs[i] += d;
    mt += c.m[i];
  }
  const auto Ls = maneuver_force_distribution(rs, c.m, {}, n, w, a);
  Eigen::Vector3d sums = Eigen::Vector3d::Zero();
  for (const auto& l : Ls) sums += l.force_lbf;
  const Eigen::Vector3d acm = a * n.cross(d) - w * w * (d - n.dot(d) * n);
  EXPECT_LT((sums - mt * acm).norm(), 1e-12);
  EXPECT_GT(sums.norm(), 1.0);
}

TEST(ManeuverForces, MomentAboutCmIsRateOfAngularMomentum) {
  const Cloud c = make_cloud();
  auto total_moment = [&](const Eigen::Vector3d& n, double w, double a) {
    const auto L = maneuver_force_distribution(c.r, c.m, c.J, n, w, a);
    Eigen::Vector3d M = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < L.size(); ++i) M += c.r[i].cross(L[i].force_lbf) + L[i].moment_ftlb;
    return M;
  };
  // Any axis: dH/dt = I_cm n theta_ddot + theta_dot^2 n x (I_cm n); its n-component is
  // I_axis theta_ddot. Terms are ~10-100 ft-lbf: 1e-12 is rounding.
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  const double w = 0.37, a = -0.26;
  const Eigen::Vector3d M = total_moment(n, w, a);
  const Eigen::Vector3d In = c.I_cm * n;
  EXPECT_LT((M - (a * In + w * w * n.cross(In))).norm(), 1e-12);
  EXPECT_NEAR(n.dot(M), axis_inertia(c.I_cm, n) * a, 1e-12);
  // At rest (theta_dot = 0, start of a maneuver): M = I_cm n theta_ddot.
  EXPECT_LT((total_moment(n, 0.0, a) - a * In).norm(), 1e-12);
  // About a principal axis of I_cm: exactly I_axis theta_ddot n, whatever theta_dot.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c.I_cm);
  const Eigen::Vector3d p = es.eigenvectors().col(0);
  const double Ip = axis_inertia(c.I_cm, p);
  EXPECT_LT((total_moment(p, w, a) - Ip * a * p).norm(), 1e-11);
}

TEST(ManeuverForces, WorksWithManeuverHistory) {
  // Applying the distribution along the 30 deg roll gives a total moment about x0 equal to
  // I_axis theta_ddot, i.e. the maneuver moment, at every time (n-component identity).
  const Cloud c = make_cloud();
  const Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  ManeuverSpec s = roll30(Switching::Continuous, 0.0);
  s.I_axis_slugft2 = axis_inertia(c.I_cm, n);
  const Maneuver m(s);
  for (double t : {0.2, 1.0, 1.9, 2.5}) {
    const auto L = maneuver_force_distribution(c.r, c.m, c.J, n, m.theta_dot(t), m.theta_ddot(t));
    Eigen::Vector3d M = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < L.size(); ++i) M += c.r[i].cross(L[i].force_lbf) + L[i].moment_ftlb;
    EXPECT_NEAR(M.x(), m.moment(t), 1e-12 * 20.0);
  }
}

TEST(ManeuverForces, BadInputThrowsNamingTheField) {
  const std::vector<Eigen::Vector3d> r = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}};
  const std::vector<double> m = {1.0, 2.0};
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  expect_invalid([&] { maneuver_force_distribution(r, {1.0}, {}, x, 0.0, 0.1); },
                 {"mass_slug.size() = 1", "2"});
  expect_invalid([&] { maneuver_force_distribution(r, m, {Eigen::Matrix3d::Zero()}, x, 0.0, 0.1); },
                 {"rotary_inertia_slugft2.size() = 1", "0 or 2"});
  expect_invalid([&] { maneuver_force_distribution(r, m, {}, Eigen::Vector3d::Zero(), 0.0, 0.1); },
                 {"axis = (0, 0, 0)"});
  expect_invalid(
      [&] {
        maneuver_force_distribution(r, {1.0, -2.0}, {}, x, 0.0, 0.1);
      },
      {"mass_slug[1] = -2", ">= 0"});
  expect_invalid([&] { maneuver_force_distribution(r, m, {}, x, std::nan(""), 0.1); },
                 {"theta_dot_rad_s = nan"});
  expect_invalid([&] { maneuver_force_distribution(r, m, {}, x, 0.0, std::nan("")); },
                 {"theta_ddot_rad_s2 = nan"});
  std::vector<Eigen::Vector3d> rn = r;
  rn[0].y() = std::nan("");
  expect_invalid([&] { maneuver_force_distribution(rn, m, {}, x, 0.0, 0.1); },
                 {"r_cm_ft[0]", "nan"});
  std::vector<Eigen::Matrix3d> J = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
  J[1](2, 2) = std::nan("");
  expect_invalid([&] { maneuver_force_distribution(r, m, J, x, 0.0, 0.1); },
                 {"rotary_inertia_slugft2[1]"});
}

}  // namespace
}  // namespace scole
