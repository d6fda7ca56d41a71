#include "maneuver/maneuver.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/text/number.hpp"

namespace scole {
namespace {

std::string vec(const Eigen::Vector3d& v) {
  return "(" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ")";
}

[[noreturn]] void bad(const std::string& field, const std::string& value,
                      const std::string& expected) {
  throw std::invalid_argument(field + " = " + value + "; expected " + expected);
}

Eigen::Vector3d unit_axis(const Eigen::Vector3d& axis, const std::string& field) {
  if (!axis.allFinite() || axis.norm() == 0.0) bad(field, vec(axis), "a finite nonzero vector");
  return axis / axis.norm();
}

// Strings are made only on failure: the time checks run in every right-hand side of the plant.
void check_finite(const char* field, double v, const char* what) {
  if (!std::isfinite(v)) bad(field, num(v), what);
}

}  // namespace

Maneuver::Maneuver(const ManeuverSpec& spec) : spec_(spec) {
  n_ = unit_axis(spec.axis, "ManeuverSpec.axis");
  check_finite("ManeuverSpec.theta_f_rad", spec.theta_f_rad, "a finite angle, rad");
  if (!(spec.I_axis_slugft2 > 0.0) || !std::isfinite(spec.I_axis_slugft2)) {
    bad("ManeuverSpec.I_axis_slugft2", num(spec.I_axis_slugft2), "a finite number > 0, slug ft^2");
  }
  if (!(spec.M_max_ftlb > 0.0) || !std::isfinite(spec.M_max_ftlb)) {
    bad("ManeuverSpec.M_max_ftlb", num(spec.M_max_ftlb), "a finite number > 0, ft-lbf");
  }
  if (spec.switching != Switching::Continuous && spec.switching != Switching::Discrete) {
    bad("ManeuverSpec.switching", std::to_string(static_cast<int>(spec.switching)),
        "Continuous or Discrete");
  }
  const bool discrete = spec.switching == Switching::Discrete;
  if (discrete && (!(spec.dt_s > 0.0) || !std::isfinite(spec.dt_s))) {
    bad("ManeuverSpec.dt_s", num(spec.dt_s),
        "a finite sample period > 0, s, with Discrete switching");
  }

  const double theta_f = std::fabs(spec.theta_f_rad);
  sign_ = spec.theta_f_rad > 0.0 ? 1.0 : (spec.theta_f_rad < 0.0 ? -1.0 : 0.0);
  alpha_ = spec.M_max_ftlb / spec.I_axis_slugft2;  // rigid rotation: I theta_ddot = M
  // Continuous bang-bang: theta_f = 2 * alpha (T/2)^2 / 2  =>  T/2 = sqrt(theta_f I / M).
  const double t_half_c = std::sqrt(theta_f / alpha_);
  if (!discrete) {
    t_half_ = t_half_c;
    theta_end_ = spec.theta_f_rad;
    return;
  }
  if (theta_f == 0.0) return;  // rest: K1 = 0, all zero
  if (t_half_c / spec.dt_s > 1e12) {
    bad("ManeuverSpec.dt_s", num(spec.dt_s),
        "at least 1e-12 of the half-maneuver time " + num(t_half_c) + " s");
  }
  // Discrete switching (Fig. 3a): first sample on or past the switching curve
  // theta_dot^2 = 2 alpha (theta_f - theta), the state being the accelerating arc from rest
  // sampled at t_k = k dt: theta_k = alpha t_k^2 / 2, theta_dot_k = alpha t_k.
  const auto on_or_past_curve = [&](long long k) {
    const double t = static_cast<double>(k) * spec.dt_s;
    const double w = alpha_ * t;
    const double th = 0.5 * alpha_ * t * t;
    return w * w >= 2.0 * alpha_ * (theta_f - th);
  };
  // Analytically K1 = ceil(t_half_c / dt); the loops settle rounding at the boundary so that
  // K1 is exactly the first sample satisfying the rule (the condition is monotone in k).
  long long K = static_cast<long long>(std::ceil(t_half_c / spec.dt_s));
  while (K > 1 && on_or_past_curve(K - 1)) --K;
  while (!on_or_past_curve(K)) ++K;
  K1_ = K;
  // Deceleration from theta_dot = alpha K1 dt at -alpha: theta_dot_k = alpha (2 K1 - k) dt,
  // first <= 0 at k = 2 K1, where it is exactly 0 (2 K1 dt is 2 * (K1 dt) in floating point
  // too). The rotation then rests at theta_end = alpha (K1 dt)^2.
  t_half_ = static_cast<double>(K1_) * spec.dt_s;
  theta_end_ = sign_ * alpha_ * t_half_ * t_half_;
}

Maneuver Maneuver::rest() { return Maneuver(ManeuverSpec{}); }

long long Maneuver::switch_step() const {
  if (spec_.switching != Switching::Discrete) {
    bad("ManeuverSpec.switching", "Continuous", "Discrete for switch_step()");
  }
  return K1_;
}

long long Maneuver::end_step() const { return 2 * switch_step(); }

double Maneuver::moment(double t_s) const {
  check_finite("t_s", t_s, "a finite time, s");
  if (t_s < 0.0) return 0.0;
  if (t_s < t_half_) return sign_ * spec_.M_max_ftlb;         // accelerate
  if (t_s < 2.0 * t_half_) return -sign_ * spec_.M_max_ftlb;  // decelerate
  return 0.0;
}

double Maneuver::moment_at_step(long long k) const {
  const long long K1 = switch_step();  // throws in Continuous mode
  if (k < 0) bad("k", std::to_string(k), "a step index >= 0");
  if (k < K1) return sign_ * spec_.M_max_ftlb;
  if (k < 2 * K1) return -sign_ * spec_.M_max_ftlb;
  return 0.0;
}

double Maneuver::theta(double t_s) const {
  check_finite("t_s", t_s, "a finite time, s");
  if (t_s <= 0.0) return 0.0;
  if (t_s < t_half_) return sign_ * 0.5 * alpha_ * t_s * t_s;
  if (t_s < 2.0 * t_half_) {
    const double r = 2.0 * t_half_ - t_s;  // time left
    return theta_end_ - sign_ * 0.5 * alpha_ * r * r;
  }
  return theta_end_;
}

double Maneuver::theta_dot(double t_s) const {
  check_finite("t_s", t_s, "a finite time, s");
  if (t_s <= 0.0) return 0.0;
  if (t_s < t_half_) return sign_ * alpha_ * t_s;
  if (t_s < 2.0 * t_half_) return sign_ * alpha_ * (2.0 * t_half_ - t_s);
  return 0.0;
}

double Maneuver::theta_ddot(double t_s) const { return moment(t_s) / spec_.I_axis_slugft2; }

double axis_inertia(const Eigen::Matrix3d& I_cm_slugft2, const Eigen::Vector3d& axis) {
  if (!I_cm_slugft2.allFinite()) bad("I_cm_slugft2", "(non-finite entry)", "a finite 3x3 matrix");
  const Eigen::Vector3d n = unit_axis(axis, "axis");
  return n.dot(I_cm_slugft2 * n);  // I_axis = n^T I_cm n
}

std::vector<NodeLoad> maneuver_force_distribution(
    const std::vector<Eigen::Vector3d>& r_cm_ft, const std::vector<double>& mass_slug,
    const std::vector<Eigen::Matrix3d>& rotary_inertia_slugft2, const Eigen::Vector3d& axis,
    double theta_dot_rad_s, double theta_ddot_rad_s2) {
  const std::size_t N = r_cm_ft.size();
  if (mass_slug.size() != N) {
    bad("mass_slug.size()", std::to_string(mass_slug.size()),
        std::to_string(N) + " (r_cm_ft.size())");
  }
  if (!rotary_inertia_slugft2.empty() && rotary_inertia_slugft2.size() != N) {
    bad("rotary_inertia_slugft2.size()", std::to_string(rotary_inertia_slugft2.size()),
        "0 or " + std::to_string(N) + " (r_cm_ft.size())");
  }
  const Eigen::Vector3d n = unit_axis(axis, "axis");
  check_finite("theta_dot_rad_s", theta_dot_rad_s, "a finite rate, rad/s");
  check_finite("theta_ddot_rad_s2", theta_ddot_rad_s2, "a finite acceleration, rad/s^2");
  const double w2 = theta_dot_rad_s * theta_dot_rad_s;

  std::vector<NodeLoad> out(N);
  for (std::size_t i = 0; i < N; ++i) {
    const std::string idx = "[" + std::to_string(i) + "]";
    const Eigen::Vector3d& r = r_cm_ft[i];
    const double m = mass_slug[i];
    if (!r.allFinite()) bad("r_cm_ft" + idx, vec(r), "a finite position, ft");
    if (!(m >= 0.0) || !std::isfinite(m))
      bad("mass_slug" + idx, num(m), "a finite mass >= 0, slug");
    // Rigid rotation about n through the centre: a_i = theta_ddot n x r_i
    //   + theta_dot^2 ((n . r_i) n - r_i)  (tangential + centripetal).
    const Eigen::Vector3d r_perp = r - n.dot(r) * n;  // distance vector from the axis
    // Eq. (22) generalized: F_i = m_i a_i. For n = x0: Eq. (22b) F_y = -z m theta_ddot,
    // Eq. (22c) F_z = y m theta_ddot, and the centripetal -theta_dot^2 (y, z) m.
    out[i].force_lbf = m * (theta_ddot_rad_s2 * n.cross(r) - w2 * r_perp);
    if (!rotary_inertia_slugft2.empty()) {
      const Eigen::Matrix3d& J = rotary_inertia_slugft2[i];
      if (!J.allFinite()) {
        bad("rotary_inertia_slugft2" + idx, "(non-finite entry)", "a finite 3x3 matrix, slug ft^2");
      }
      // d/dt (J_i omega) with omega = theta_dot n and J_i fixed in the body:
      // J_i n theta_ddot + omega x (J_i omega).
      const Eigen::Vector3d Jn = J * n;
      out[i].moment_ftlb = theta_ddot_rad_s2 * Jn + w2 * n.cross(Jn);
    }
  }
  return out;
}

}  // namespace scole
