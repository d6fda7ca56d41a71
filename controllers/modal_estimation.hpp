// Modal state estimation and modal force implementation (Sec. VI.d, Eq. 49-55).
//
// Inputs and outputs:
//   in   X: N x n mass-normalized modal matrix (X^T M X = I, Eq. 24d), the columns are the n
//        modeled modes, rows the N finite-element DOFs (ft, rad per slug^1/2)
//        M: N x N mass matrix (slug, slug ft^2)
//        DOF index lists (0-based rows of X) of the sensors and actuators
//   out  modal_filter: X^T M (n x N), u = X^T M x (Eq. 51)
//        PseudoInverseEstimator: u = B_s^+ x_s (Eq. 54), observation spillover B_ns B_s^+
//        (Eq. 55)
//        distributed / projection / inversion actuation: command forces F_c (lbf, ft-lbf)
//        from the modal command forces f_c (Eq. 50 and the inversion of Eq. 29b)
//
// Rank decisions use an SVD with an explicit tolerance relative to the largest singular
// value (kDefaultRankTolerance unless given). Bad input throws std::invalid_argument naming
// the parameter, its value and what was expected.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace scole {

// Singular values below this fraction of the largest count as zero.
inline constexpr double kDefaultRankTolerance = 1e-10;

// Rows `dofs` of X (B_s or B_a of Eq. 52). Throws on an index out of range or repeated.
Eigen::MatrixXd select_rows(const Eigen::MatrixXd& X, const std::vector<Eigen::Index>& dofs);
// The DOFs 0..N-1 not in `dofs`, ascending (the complement x_ns of Eq. 52).
std::vector<Eigen::Index> complement_dofs(Eigen::Index N, const std::vector<Eigen::Index>& dofs);

// Eq. 51: the modal filter X^T M (distributed sensing, u = X^T M x). X is N x n, M N x N.
Eigen::MatrixXd modal_filter(const Eigen::MatrixXd& X, const Eigen::MatrixXd& M);

// Eq. 50: the distributed force F_c = M X f_c at every DOF (f_c of length n).
Eigen::VectorXd distributed_actuation(const Eigen::MatrixXd& M, const Eigen::MatrixXd& X,
                                      const Eigen::VectorXd& f_c);

// Modal estimation by pseudo-inversion (Eq. 52-55). B_s is s x c: the rows of X at the s
// sensor DOFs for the c estimated modes. u = B_s^+ x_s is exact when x lies in the span of
// the c modes and B_s has full column rank (s >= c needed); with rank(B_s) < c it is the
// minimum-norm least-squares estimate (full_column_rank() says which).
class PseudoInverseEstimator {
 public:
  explicit PseudoInverseEstimator(const Eigen::MatrixXd& B_s,
                                  double rank_tol = kDefaultRankTolerance);
  // B_s = rows `sensor_dofs` of X.
  static PseudoInverseEstimator from_sensor_dofs(const Eigen::MatrixXd& X,
                                                 const std::vector<Eigen::Index>& sensor_dofs,
                                                 double rank_tol = kDefaultRankTolerance);

  // Eq. 54: u = B_s^+ x_s; x_s of length s.
  Eigen::VectorXd estimate(const Eigen::VectorXd& x_s) const;
  // Eq. 55: the observation spillover matrix B_ns B_s^+ (N-s x s); B_ns has c columns. It
  // assigns x_ns = B_ns B_s^+ x_s to the unmeasured DOFs.
  Eigen::MatrixXd observation_spillover(const Eigen::MatrixXd& B_ns) const;

  const Eigen::MatrixXd& pseudo_inverse() const { return pinv_; }  // c x s
  Eigen::Index sensors() const { return pinv_.cols(); }
  Eigen::Index modes() const { return pinv_.rows(); }
  Eigen::Index rank() const { return rank_; }
  bool full_column_rank() const { return rank_ == modes(); }

 private:
  Eigen::MatrixXd pinv_;
  Eigen::Index rank_ = 0;
};

// Projection actuation (Ref. 9): Eq. 50 restricted to the actuator DOFs, F_a = (M X)_a f_c,
// the rows of M X at the p actuator DOFs; zero force elsewhere. This is the "projected"
// approximation of the distributed force: the realized modal forces X^T F = X_a^T (M X)_a f_c
// equal f_c only when every DOF carries an actuator (or M X vanishes off the actuators).
class ProjectionActuation {
 public:
  ProjectionActuation(const Eigen::MatrixXd& M, const Eigen::MatrixXd& X,
                      const std::vector<Eigen::Index>& actuator_dofs);
  // F_a (length p) for the modal command forces f_c (length n).
  Eigen::VectorXd forces(const Eigen::VectorXd& f_c) const;
  const Eigen::MatrixXd& matrix() const { return P_; }  // p x n
  const std::vector<Eigen::Index>& actuator_dofs() const { return dofs_; }

 private:
  Eigen::MatrixXd P_;
  std::vector<Eigen::Index> dofs_;
};

// Inversion actuation (Ref. 8): actuator forces F_a at p DOFs whose modal forces
// f = B_a^T F_a (Eq. 29b with B_a the rows of X at the actuator DOFs) equal f_c exactly for
// the c <= p controlled modes: F_a = (B_ac^T)^+ f_c, B_ac the controlled columns of B_a,
// the minimum-norm solution. The other modeled modes receive B_a^T F_a (control spillover).
// Throws std::invalid_argument when more modes are controlled than modeled, a mode index is
// out of range or repeated, c > p, or B_ac^T is rank-deficient (an actuator set that cannot
// realize the inversion); the message names the modes and actuator DOFs.
class InversionActuation {
 public:
  InversionActuation(const Eigen::MatrixXd& X, const std::vector<Eigen::Index>& actuator_dofs,
                     const std::vector<Eigen::Index>& controlled_modes,
                     double rank_tol = kDefaultRankTolerance);
  // F_a (length p) for the command forces f_c of the controlled modes (length c, in the
  // order of controlled_modes).
  Eigen::VectorXd forces(const Eigen::VectorXd& f_c) const;
  // All n modeled modal forces B_a^T F_a of actuator forces F_a (length p).
  Eigen::VectorXd modal_forces(const Eigen::VectorXd& F_a) const;

  const Eigen::MatrixXd& matrix() const { return T_; }  // p x c, (B_ac^T)^+
  const std::vector<Eigen::Index>& actuator_dofs() const { return dofs_; }
  const std::vector<Eigen::Index>& controlled_modes() const { return modes_; }

 private:
  Eigen::MatrixXd B_a_;  // p x n
  Eigen::MatrixXd T_;    // p x c
  std::vector<Eigen::Index> dofs_;
  std::vector<Eigen::Index> modes_;
};

}  // namespace scole
