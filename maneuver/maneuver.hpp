// Rigid-body maneuver command of the SCOLE co-simulation (Sec. IV) and the maneuver force
// distribution of Eq. (22).
//
// Inputs and outputs:
//   in   ManeuverSpec: axis n (x0y0z0 components, any nonzero length; normalized here),
//        theta_f_rad (rad, any sign; 0 = rest), I_axis_slugft2 = n^T I_cm n (slug ft^2),
//        M_max_ftlb (ft-lbf), switching (Continuous | Discrete), dt_s (s, Discrete only)
//   out  moment(t) about n, ft-lbf; theta(t) rad, theta_dot(t) rad/s, theta_ddot(t) rad/s^2
//        of the rigid rotation I theta_ddot = moment; duration() s. Time t in s from the
//        maneuver start (t = 0 is step 0); before it and after duration() all rest.
//   in   maneuver_force_distribution: node positions from the centre of mass r_i (ft), node
//        masses m_i (slug), optional node rotary inertias J_i (slug ft^2, 3x3), n,
//        theta_dot (rad/s), theta_ddot (rad/s^2)
//   out  per node: force (lbf) and moment (ft-lbf), components in x0y0z0 like r_i
//
// Minimum-time rest-to-rest rotation about a fixed axis through the centre of mass
// (bang-bang), with alpha = M_max / I_axis:
//   Continuous: +M_max on [0, T/2), -M_max on [T/2, T), T = 2 sqrt(|theta_f| I / M_max);
//     ends exactly at theta_f with zero rate.
//   Discrete (Fig. 3a): the moment is decided only at t_k = k dt and held over [t_k, t_k+1).
//     Rule: accelerate (+M_max) until the first sample K1 at which the sampled state is on or
//     past the continuous policy's switching curve, theta_dot^2 >= 2 alpha (theta_f - theta);
//     then decelerate (-M_max) until the first sample at which theta_dot <= 0, then 0 for
//     good. From rest the curve is reached at t = T/2, so K1 = ceil(T / (2 dt)) and the
//     rate returns to exactly 0 at sample K2 = 2 K1: the rotation ends at rest at
//     theta_end = alpha (K1 dt)^2, overshooting theta_f by
//     0 <= theta_end - theta_f = alpha ((K1 dt)^2 - (T/2)^2) < alpha dt (T + dt),
//     and |theta_discrete(t) - theta_continuous(t)| never exceeds that final error.
//     duration() = 2 K1 dt. The residual error is left to the vibration controller's
//     rigid-body feedback (Sec. IV).
//   Negative theta_f mirrors everything (moment -M_max first).
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace scole {

enum class Switching { Continuous, Discrete };

struct ManeuverSpec {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // rotation axis n, x0y0z0, nonzero
  double theta_f_rad = 0.0;                         // target angle, rad (0 = rest maneuver)
  double I_axis_slugft2 = 1.0;                      // n^T I_cm n, slug ft^2, > 0
  double M_max_ftlb = 1.0;                          // maximum moment about n, ft-lbf, > 0
  Switching switching = Switching::Continuous;
  double dt_s = 0.0;  // sample period, s, > 0 when switching == Discrete
};

class Maneuver {
 public:
  // Validates the spec; throws std::invalid_argument naming the field.
  explicit Maneuver(const ManeuverSpec& spec);
  // No maneuver: everything 0, duration 0.
  static Maneuver rest();

  const ManeuverSpec& spec() const { return spec_; }
  const Eigen::Vector3d& axis() const { return n_; }   // unit vector
  double duration() const { return 2.0 * t_half_; }    // s
  double switch_time() const { return t_half_; }       // s, start of the deceleration
  double theta_end_rad() const { return theta_end_; }  // angle at rest after the maneuver
  double final_error_rad() const { return theta_end_ - spec_.theta_f_rad; }
  // Discrete only: the sample K1 at which deceleration starts and K2 = 2 K1 at which the
  // moment becomes 0 (0 for a rest maneuver). Throw in Continuous mode.
  long long switch_step() const;
  long long end_step() const;

  // Commanded moment about n at time t (s), ft-lbf; right-continuous at the switches.
  double moment(double t_s) const;
  // Discrete only: the moment held over [t_k, t_k+1), ft-lbf. Throws on k < 0 or in
  // Continuous mode.
  double moment_at_step(long long k) const;
  // moment(t) n, ft-lbf, x0y0z0.
  Eigen::Vector3d moment_vector(double t_s) const { return moment(t_s) * n_; }

  double theta(double t_s) const;       // rad
  double theta_dot(double t_s) const;   // rad/s
  double theta_ddot(double t_s) const;  // rad/s^2 (= moment / I_axis)

 private:
  ManeuverSpec spec_;
  Eigen::Vector3d n_;
  double sign_ = 0.0;       // sign of theta_f (0 for rest)
  double alpha_ = 0.0;      // M_max / I_axis, rad/s^2
  double t_half_ = 0.0;     // duration of the acceleration phase, s
  double theta_end_ = 0.0;  // final angle, rad
  long long K1_ = 0;        // Discrete: switch sample
};

// n^T I_cm n for the unit vector along axis (slug ft^2). Throws on a zero or non-finite axis.
double axis_inertia(const Eigen::Matrix3d& I_cm_slugft2, const Eigen::Vector3d& axis);

struct NodeLoad {
  Eigen::Vector3d force_lbf = Eigen::Vector3d::Zero();
  Eigen::Vector3d moment_ftlb = Eigen::Vector3d::Zero();
};

// Eq. (22), generalized to any axis n: the load that makes every node follow the rigid
// rotation about n through the centre of mass exactly, i.e. m_i times the rigid-body
// acceleration of node i (plus, with rotary inertia, the rate of its angular momentum):
//   F_i = m_i (theta_ddot n x r_i - theta_dot^2 (r_i - (n . r_i) n))
//   M_i = theta_ddot J_i n + theta_dot^2 n x (J_i n)
// Signs: r_i from the centre of rotation to node i; positive theta about n by the right-hand
// rule; F_i, M_i are the loads to apply to the structure. For n = x0 this is Eq. (22b, c),
// F_y = -z m theta_ddot, F_z = y m theta_ddot, plus the centripetal part -theta_dot^2 (0, y, z)
// m (the printed Eq. 22a, F_x = x m theta_dot^2, is garbled: no centripetal force acts along
// the axis). If r_i are centre-of-mass relative the forces sum to 0, and the total moment about
// the centre of mass is I_cm n theta_ddot + theta_dot^2 n x (I_cm n), i.e. I_axis theta_ddot n
// when n is a principal axis (its n-component is I_axis theta_ddot always).
// rotary_inertia_slugft2: empty (point masses) or one 3x3 per node (zeros allowed).
// Throws std::invalid_argument on mismatched sizes, negative or non-finite masses, non-finite
// positions, inertias or rates, or a zero axis.
std::vector<NodeLoad> maneuver_force_distribution(
    const std::vector<Eigen::Vector3d>& r_cm_ft, const std::vector<double>& mass_slug,
    const std::vector<Eigen::Matrix3d>& rotary_inertia_slugft2, const Eigen::Vector3d& axis,
    double theta_dot_rad_s, double theta_ddot_rad_s2);

}  // namespace scole
