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
// Phi(s) maps the element DOFs to the displacement of the tube's centreline (cubic Hermite
// bending, linear axial), r the position from c. The tubes' polar rotary inertia (rho J, about
// 1e-4 slug ft^2 for the mast) is left out of the rotating-frame terms: it is eight orders below
// the stiffness it would modify.
#pragma once

#include <Eigen/Dense>

#include "fem.hpp"

namespace scole {

struct RotatingTerms {
  Eigen::Vector3d axis;    // n, unit
  Eigen::Vector3d centre_ft;  // c
  Eigen::MatrixXd G1, Kc1, Kns1;
  Eigen::VectorXd Fa, Fcen;
  Eigen::MatrixXd M_translational;  // int rho Phi^T Phi + point and rigid-body masses (check)
};

RotatingTerms rotating_terms(const FEModel& fe, const Eigen::Vector3d& axis,
                             const Eigen::Vector3d& centre_ft);

// 3 x 12 matrix: global displacement of the centreline at xi = s / L in [0, 1] from the
// element's 12 global DOF.
Eigen::Matrix<double, 3, 12> element_shape(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                                           double xi);

}  // namespace scole
