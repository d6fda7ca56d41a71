// Assembly of the global mass and stiffness matrices of a frame structure (3D Euler-Bernoulli
// tube elements with consistent mass, point masses, rigid bodies), and its rigid-body
// properties. Dense matrices for the shipped meshes (a few hundred DOF); sparse ones, with the
// same entries, for fine meshes (thousands of DOF).
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "actuators/actuator.hpp"
#include "plant/structure.hpp"

namespace scole {

struct MassProperties {
  double mass_slug = 0;
  Eigen::Vector3d cm_ft = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_cm_slugft2 = Eigen::Matrix3d::Zero();      // about the centre of mass
  Eigen::Matrix3d inertia_origin_slugft2 = Eigen::Matrix3d::Zero();  // about the x0y0z0 origin
};

struct FEModel {
  Structure structure;
  Eigen::MatrixXd M;  // consistent mass, slug / slug ft / slug ft^2 blocks
  Eigen::MatrixXd K;  // stiffness, lbf/ft / lbf / lbf ft blocks
  int dof() const { return static_cast<int>(M.rows()); }
  static int index(int node, int dir) { return 6 * node + dir; }
};

// The same matrices stored sparse (compressed columns, both triangles).
struct SparseFEModel {
  using Matrix = Eigen::SparseMatrix<double>;
  Structure structure;
  Matrix M, K;
  int dof() const { return static_cast<int>(M.rows()); }
};

// 12x12 element matrices in local axes (x along the element), DOF order
// [u1 v1 w1 tx1 ty1 tz1 u2 v2 w2 tx2 ty2 tz2].
Eigen::Matrix<double, 12, 12> beam_stiffness_local(const Material& mat, const TubeSection& s,
                                                   double L);
Eigen::Matrix<double, 12, 12> beam_mass_local(const Material& mat, const TubeSection& s, double L);
// Rotation whose rows are the element's local axes expressed in x0y0z0.
Eigen::Matrix3d element_frame(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);

// Validates the structure (throws std::invalid_argument naming what is wrong) and assembles.
FEModel assemble(const Structure& s);
// The same, sparse (no dense n x n matrix is formed).
SparseFEModel assemble_sparse(const Structure& s);

// The six rigid-body motions about the origin of x0y0z0 as columns (translations x, y, z, then
// small rotations about x, y, z).
Eigen::MatrixXd rigid_body_modes(const Structure& s);

// Mass, centre of mass and inertia from the assembled mass matrix: Phi_R^T M Phi_R.
MassProperties mass_properties(const FEModel& m);
MassProperties mass_properties(const SparseFEModel& m);

// The input matrix of actuators at (node, dir): one unit column per actuator. Throws
// std::invalid_argument naming an actuator whose node or DOF does not exist.
Eigen::MatrixXd actuator_matrix(int dof, const std::vector<ActuatorSpec>& acts);

}  // namespace scole
