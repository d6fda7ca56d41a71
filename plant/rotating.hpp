// First-order perturbation terms of a structure whose reference frame rotates about a fixed
// axis n through the centre of mass c at rate theta_dot(t) (Sec. III, Eq. 19-21, derived for the
// FE discretization). With x the small displacements of every node DOF measured in the nominal
// rotating frame (rigid-body perturbations included),
//
//   M x'' + theta_dot G1 x' + (K + theta_dot^2 Kc1 + theta_ddot Kns1) x
//       = F_ext - theta_ddot Fa - theta_dot^2 Fcen                                     (Eq. 19)
//
//   G1   = 2 int rho Phi^T n~ Phi  (+ rigid bodies: J n~ + n~ J - (J n)~)      gyroscopic G
//   Kc1  =   int rho Phi^T n~ n~ Phi  (+ n~ J n~ - (J n)~ n~)                  centrifugal, in K_S
//   Kns1 =   int rho Phi^T n~ Phi     (+ J n~)                                 K_NS(omega0_dot)
//   Fa   =   int rho Phi^T n~ r       (+ J n)        the load that makes every point follow the
//   Fcen =   int rho Phi^T n~ n~ r    (+ n~ J n)     rigid rotation: Eq. 22 in FE form
//
// Rigid-body consistency: written for the node displacements, a small rigid rotation x = b x p
// of the whole structure is exact only to first order, and under the zero-order accelerations
// of the maneuver (or the tidal field) the neglected second-order part carries a first-order
// load: without the preload's geometric stiffness the rigid rotations would feel a spurious
// spring (-I theta_dot^2 for a perturbation of the roll itself). The terms are therefore
// corrected on the rigid rotations about the centre of mass Q (Q^T M Q = J): with
// D = (exact rigid-body term) - Q^T (term) Q, the term gains M Q J^-1 D J^-1 Q^T M, which
// changes nothing for motions M-orthogonal to Q (the elastic modes) and makes the rigid
// rotations obey the linearized Euler equations:
//   G: J n~ + n~ J - (J n)~,   Kc: n~ J n~ - (J n)~ n~,   Kns: J n~,
//   gravity gradient: -3 w_o^2 (e~ J e~ - (J e)~ e~).
// The preload's coupling of the rigid rotations with the elastic modes, of relative size
// theta_dot^2 / w_1^2, is not modeled.
//
// Phi(s) maps the element DOFs to the displacement of the tube's centreline (cubic Hermite
// bending, linear axial), r the position from c. The tubes' polar rotary inertia (rho J, about
// 1e-4 slug ft^2 for the mast) is left out of the rotating-frame terms: it is eight orders below
// the stiffness it would modify.
#pragma once

#include <Eigen/Dense>

#include "plant/fem.hpp"

namespace scole {

struct RotatingTerms {
  Eigen::Vector3d axis;       // n, unit
  Eigen::Vector3d centre_ft;  // c
  Eigen::MatrixXd G1, Kc1, Kns1;
  Eigen::VectorXd Fa, Fcen;
  Eigen::MatrixXd M_translational;  // int rho Phi^T Phi + point and rigid-body masses (check)
};

// Gravity-gradient (tidal) terms in orbit, zero gravity being the default (Table 1). With the
// local vertical e (a unit vector in the body frame, turning with the maneuver) and the orbital
// rate w_o^2 = mu / R^3, each mass element feels w_o^2 (3 e e^T - I) r and a rigid body the
// torque 3 w_o^2 e x (J e). With P = e e^T, to first order
//   M x'' + ... + K_gg x = F_gg,
//   K_gg = -w_o^2 (3 sum_j P_j K[j] - K[I]),   F_gg = w_o^2 (3 sum_j P_j F[j] - F[I]),
// j over the six entries (00, 11, 22, 01, 02, 12) of the symmetric P.
struct GravityGradientBasis {
  // K[j] carries the rigid-body correction for its dyad entry (see above), K_I none.
  Eigen::MatrixXd K[6], K_I;
  Eigen::VectorXd F[6], F_I;
};
GravityGradientBasis gravity_gradient_basis(const FEModel& fe, const Eigen::Vector3d& centre_ft);
// The six entries of P = e e^T in the basis order.
Eigen::Matrix<double, 6, 1> dyad_entries(const Eigen::Vector3d& e);

// Loads: Fa and Fcen alone (the matrices are left empty), the same values bit for bit; what
// the maneuver's loads need without four dof x dof matrices.
enum class RotatingParts { All, Loads };
RotatingTerms rotating_terms(const FEModel& fe, const Eigen::Vector3d& axis,
                             const Eigen::Vector3d& centre_ft,
                             RotatingParts parts = RotatingParts::All);

// 3 x 12 matrix: global displacement of the centreline at xi = s / L in [0, 1] from the
// element's 12 global DOF.
Eigen::Matrix<double, 3, 12> element_shape(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                                           double xi);

}  // namespace scole
