#include "plant/rotating.hpp"

#include <cmath>

namespace scole {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}
// 4-point Gauss-Legendre on [0, 1]: exact for the degree-6 products of cubic shapes.
constexpr double gx[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281,
                          0.9305681557970263};
constexpr double gw[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731,
                          0.1739274225687269};

// The rigid rotations about c along x0, y0, z0 (dof x 3).
Eigen::MatrixXd rigid_rotations(const Structure& s, const Eigen::Vector3d& c) {
  const Eigen::MatrixXd R = rigid_body_modes(s);
  Eigen::MatrixXd Q(R.rows(), 3);
  for (int d = 0; d < 3; ++d) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(d);
    Q.col(d) = R.middleCols(3, 3) * e - R.leftCols(3) * e.cross(c);
  }
  return Q;
}

// Adds M Q J^-1 (exact - Q^T A Q) J^-1 Q^T M to A.
void make_rigid_consistent(Eigen::MatrixXd& A, const Eigen::Matrix3d& exact,
                           const Eigen::MatrixXd& MQ, const Eigen::MatrixXd& Q,
                           const Eigen::Matrix3d& Jinv) {
  const Eigen::Matrix3d D = exact - Q.transpose() * A * Q;
  A.noalias() += MQ * (Jinv * D * Jinv) * MQ.transpose();
}

}  // namespace

Eigen::Matrix<double, 3, 12> element_shape(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                                           double xi) {
  const double L = (p2 - p1).norm();
  const Eigen::Matrix3d R = element_frame(p1, p2);
  const double h1 = 1 - 3 * xi * xi + 2 * xi * xi * xi, h2 = xi - 2 * xi * xi + xi * xi * xi;
  const double h3 = 3 * xi * xi - 2 * xi * xi * xi, h4 = -xi * xi + xi * xi * xi;
  Eigen::Matrix<double, 3, 12> N = Eigen::Matrix<double, 3, 12>::Zero();
  N(0, 0) = 1 - xi;
  N(0, 6) = xi;
  // v with theta_z = dv/dx; w with theta_y = -dw/dx (as in beam_stiffness_local).
  N(1, 1) = h1;
  N(1, 5) = L * h2;
  N(1, 7) = h3;
  N(1, 11) = L * h4;
  N(2, 2) = h1;
  N(2, 4) = -L * h2;
  N(2, 8) = h3;
  N(2, 10) = -L * h4;
  Eigen::Matrix<double, 12, 12> T = Eigen::Matrix<double, 12, 12>::Zero();
  for (int b = 0; b < 4; ++b) T.block<3, 3>(3 * b, 3 * b) = R;
  return R.transpose() * N * T;
}

Eigen::Matrix<double, 6, 1> dyad_entries(const Eigen::Vector3d& e) {
  Eigen::Matrix<double, 6, 1> p;
  p << e.x() * e.x(), e.y() * e.y(), e.z() * e.z(), e.x() * e.y(), e.x() * e.z(), e.y() * e.z();
  return p;
}

namespace {

// The entries (00, 11, 22, 01, 02, 12) of a symmetric 3 x 3 dyad, in the basis order.
constexpr int kDyadA[6] = {0, 1, 2, 0, 0, 1}, kDyadB[6] = {0, 1, 2, 1, 2, 2};

// E_j: the symmetric unit dyad of entry j (both off-diagonal entries set for j >= 3).
Eigen::Matrix3d unit_dyad(int j) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(kDyadA[j], kDyadB[j]) = 1.0;
  m(kDyadB[j], kDyadA[j]) = 1.0;
  return m;
}

// One tube's int rho Phi^T E_j Phi and int rho Phi^T E_j r, and int rho Phi^T r into F_I.
void add_element_gravity(const Structure& s, const Element& e, const Eigen::Vector3d& centre_ft,
                         GravityGradientBasis& g) {
  const Eigen::Vector3d& p1 = s.nodes[e.n1].p_ft;
  const Eigen::Vector3d& p2 = s.nodes[e.n2].p_ft;
  const double L = (p2 - p1).norm();
  const double rhoA = s.materials.at(e.material).rho_slug_per_ft3 * e.section.area_ft2();
  const int idx[2] = {6 * e.n1, 6 * e.n2};
  for (int q = 0; q < 4; ++q) {
    const Eigen::Matrix<double, 3, 12> N = element_shape(p1, p2, gx[q]);
    const double w = gw[q] * L * rhoA;
    const Eigen::Vector3d r = p1 + gx[q] * (p2 - p1) - centre_ft;
    const Eigen::Matrix<double, 12, 1> fr = w * N.transpose() * r;
    for (int a = 0; a < 2; ++a) g.F_I.segment<6>(idx[a]) += fr.segment<6>(6 * a);
    for (int j = 0; j < 6; ++j) {
      const Eigen::Matrix<double, 12, 12> k = w * N.transpose() * unit_dyad(j) * N;
      const Eigen::Matrix<double, 12, 1> f = w * N.transpose() * (unit_dyad(j) * r);
      for (int a = 0; a < 2; ++a) {
        g.F[j].segment<6>(idx[a]) += f.segment<6>(6 * a);
        for (int b = 0; b < 2; ++b)
          g.K[j].block<6, 6>(idx[a], idx[b]) += k.block<6, 6>(6 * a, 6 * b);
      }
    }
  }
}

// A point mass m at `node`.
void add_point_gravity(const Structure& s, int node, double m, const Eigen::Vector3d& centre_ft,
                       GravityGradientBasis& g) {
  const int o = 6 * node;
  const Eigen::Vector3d r = s.nodes[node].p_ft - centre_ft;
  g.F_I.segment<3>(o) += m * r;
  for (int j = 0; j < 6; ++j) {
    g.K[j].block<3, 3>(o, o) += m * unit_dyad(j);
    g.F[j].segment<3>(o) += m * unit_dyad(j) * r;
  }
}

// The rigid body's rotation part: torque 3 w^2 e x (J e) and its first-order change with the
// small rotation beta, 3 w^2 (e~ J e~ - (J e)~ e~) beta; both bilinear in e, hence linear in P.
void add_rigid_body_gravity(const RigidBody& rb, GravityGradientBasis& g) {
  const int o = 6 * rb.node + 3;
  const Eigen::Matrix3d& J = rb.inertia_cm_slugft2;
  auto B = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    return Eigen::Matrix3d(skew(u) * J * skew(v) - skew(J * u) * skew(v));
  };
  auto C = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    return Eigen::Vector3d(u.cross(J * v));
  };
  for (int j = 0; j < 6; ++j) {
    const Eigen::Vector3d u = Eigen::Vector3d::Unit(kDyadA[j]);
    const Eigen::Vector3d v = Eigen::Vector3d::Unit(kDyadB[j]);
    // Diagonal entries: B(u, u); a pair (j >= 3): B(u, v) + B(v, u), P_ab counted once.
    const Eigen::Matrix3d b = j < 3 ? B(u, u) : Eigen::Matrix3d(B(u, v) + B(v, u));
    const Eigen::Vector3d c = j < 3 ? C(u, u) : Eigen::Vector3d(C(u, v) + C(v, u));
    // The rigid body's terms enter as 3 w^2 P_j (...): divide out the 3 of the basis form.
    g.K[j].block<3, 3>(o, o) += b;
    g.F[j].segment<3>(o) += c;
  }
}

// Rigid-body consistency (see the header): on the rigid rotations the tidal stiffness is
// -3 w^2 (e~ J e~ - (J e)~ e~) for the whole structure, i.e. in the basis form
// -w^2 (3 sum P_j K[j] - K_I): Q^T (3 sum P_j K[j] - K_I) Q must equal 3 sum P_j B_j(J).
// K_I has no rotation part (Q^T K_I Q = Q^T M_t Q); give each K[j] its share.
void make_gravity_rigid_consistent(const FEModel& fe, const Eigen::Vector3d& centre_ft,
                                   GravityGradientBasis& g) {
  const Eigen::MatrixXd Q = rigid_rotations(fe.structure, centre_ft), MQ = fe.M * Q;
  const Eigen::Matrix3d Jsys = Q.transpose() * MQ, Jinv = Jsys.inverse();
  const Eigen::Matrix3d QKIQ = Q.transpose() * g.K_I * Q;
  for (int j = 0; j < 6; ++j) {
    const Eigen::Vector3d u = Eigen::Vector3d::Unit(kDyadA[j]);
    const Eigen::Vector3d v = Eigen::Vector3d::Unit(kDyadB[j]);
    auto B = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
      return Eigen::Matrix3d(skew(x) * Jsys * skew(y) - skew(Jsys * x) * skew(y));
    };
    const Eigen::Matrix3d b = j < 3 ? B(u, u) : Eigen::Matrix3d(B(u, v) + B(v, u));
    // With the diagonal entries summing to 1 (|e| = 1), K_I's part is shared among them.
    const Eigen::Matrix3d target = j < 3 ? Eigen::Matrix3d(b + QKIQ / 3.0) : b;
    make_rigid_consistent(g.K[j], target, MQ, Q, Jinv);
  }
}

}  // namespace

GravityGradientBasis gravity_gradient_basis(const FEModel& fe, const Eigen::Vector3d& centre_ft) {
  const Structure& s = fe.structure;
  const int n = fe.dof();
  GravityGradientBasis g;
  for (int j = 0; j < 6; ++j) {
    g.K[j] = Eigen::MatrixXd::Zero(n, n);
    g.F[j] = Eigen::VectorXd::Zero(n);
  }
  g.F_I = Eigen::VectorXd::Zero(n);
  // The translational field: int rho Phi^T E_j Phi and int rho Phi^T E_j r (as rotating_terms).
  const RotatingTerms unit = rotating_terms(fe, Eigen::Vector3d::UnitX(), centre_ft);
  g.K_I = unit.M_translational;
  for (const auto& e : s.elements) add_element_gravity(s, e, centre_ft, g);
  for (const auto& pm : s.point_masses) add_point_gravity(s, pm.node, pm.mass_slug, centre_ft, g);
  for (const auto& rb : s.rigid_bodies) {
    add_point_gravity(s, rb.node, rb.mass_slug, centre_ft, g);
    add_rigid_body_gravity(rb, g);
  }
  make_gravity_rigid_consistent(fe, centre_ft, g);
  return g;
}

namespace {

// The rotating frame's axis n as n~ and n~ n~, and which parts are wanted.
struct Rotation {
  Eigen::Matrix3d nx, nxx;
  bool matrices;
};

// One tube's int rho Phi^T (Phi, 2 n~ Phi, n~ n~ Phi, n~ Phi) and int rho Phi^T (n~ r, n~ n~ r).
void add_element_rotating(const Structure& s, const Element& e, const Eigen::Vector3d& centre_ft,
                          const Rotation& rot, RotatingTerms& rt) {
  const bool matrices = rot.matrices;
  const Eigen::Matrix3d &nx = rot.nx, &nxx = rot.nxx;
  const Eigen::Vector3d& p1 = s.nodes[e.n1].p_ft;
  const Eigen::Vector3d& p2 = s.nodes[e.n2].p_ft;
  const double L = (p2 - p1).norm();
  const double rhoA = s.materials.at(e.material).rho_slug_per_ft3 * e.section.area_ft2();
  Eigen::Matrix<double, 12, 12> mt, g, kc, kn;
  mt.setZero();
  g.setZero();
  kc.setZero();
  kn.setZero();
  Eigen::Matrix<double, 12, 1> fa, fc;
  fa.setZero();
  fc.setZero();
  for (int q = 0; q < 4; ++q) {
    const Eigen::Matrix<double, 3, 12> N = element_shape(p1, p2, gx[q]);
    const double w = gw[q] * L * rhoA;
    const Eigen::Vector3d r = p1 + gx[q] * (p2 - p1) - centre_ft;
    if (matrices) {
      mt += w * N.transpose() * N;
      g += w * 2.0 * N.transpose() * nx * N;
      kc += w * N.transpose() * nxx * N;
      kn += w * N.transpose() * nx * N;
    }
    fa += w * N.transpose() * (nx * r);
    fc += w * N.transpose() * (nxx * r);
  }
  const int idx[2] = {6 * e.n1, 6 * e.n2};
  for (int a = 0; a < 2; ++a) {
    rt.Fa.segment<6>(idx[a]) += fa.segment<6>(6 * a);
    rt.Fcen.segment<6>(idx[a]) += fc.segment<6>(6 * a);
    for (int b = 0; matrices && b < 2; ++b) {
      rt.M_translational.block<6, 6>(idx[a], idx[b]) += mt.block<6, 6>(6 * a, 6 * b);
      rt.G1.block<6, 6>(idx[a], idx[b]) += g.block<6, 6>(6 * a, 6 * b);
      rt.Kc1.block<6, 6>(idx[a], idx[b]) += kc.block<6, 6>(6 * a, 6 * b);
      rt.Kns1.block<6, 6>(idx[a], idx[b]) += kn.block<6, 6>(6 * a, 6 * b);
    }
  }
}

// A point mass m at `node`.
void add_point_rotating(const Structure& s, int node, double m, const Eigen::Vector3d& centre_ft,
                        const Rotation& rot, RotatingTerms& rt) {
  const Eigen::Matrix3d &nx = rot.nx, &nxx = rot.nxx;
  const int o = 6 * node;
  const Eigen::Vector3d r = s.nodes[node].p_ft - centre_ft;
  if (rot.matrices) {
    rt.M_translational.block<3, 3>(o, o) += m * Eigen::Matrix3d::Identity();
    rt.G1.block<3, 3>(o, o) += 2.0 * m * nx;
    rt.Kc1.block<3, 3>(o, o) += m * nxx;
    rt.Kns1.block<3, 3>(o, o) += m * nx;
  }
  rt.Fa.segment<3>(o) += m * nx * r;
  rt.Fcen.segment<3>(o) += m * nxx * r;
}

// A rigid body's rotation part. Linearized Euler equation in the rotating frame,
// omega1 = beta' + omega0 x beta:
// J beta'' + (J w~ + w~ J - (J w)~) beta' + (J w'~ + w~ J w~ - (J w)~ w~) beta
//   = M1 - (J w' + w x J w).
void add_rigid_body_rotating(const RigidBody& rb, const Rotation& rot, RotatingTerms& rt) {
  const Eigen::Matrix3d& nx = rot.nx;
  const int o = 6 * rb.node + 3;
  const Eigen::Matrix3d& J = rb.inertia_cm_slugft2;
  const Eigen::Matrix3d Jnx = skew(J * rt.axis);
  if (rot.matrices) {
    rt.G1.block<3, 3>(o, o) += J * nx + nx * J - Jnx;
    rt.Kc1.block<3, 3>(o, o) += nx * J * nx - Jnx * nx;
    rt.Kns1.block<3, 3>(o, o) += J * nx;
  }
  rt.Fa.segment<3>(o) += J * rt.axis;
  rt.Fcen.segment<3>(o) += nx * (J * rt.axis);
}

// The rigid rotations about the centre of mass obey the linearized Euler equations.
void make_rotating_rigid_consistent(const FEModel& fe, const Eigen::Matrix3d& nx,
                                    RotatingTerms& rt) {
  const Eigen::MatrixXd Q = rigid_rotations(fe.structure, rt.centre_ft), MQ = fe.M * Q;
  const Eigen::Matrix3d Jsys = Q.transpose() * MQ, Jinv = Jsys.inverse();
  const Eigen::Matrix3d Jn = skew(Jsys * rt.axis);
  make_rigid_consistent(rt.G1, Jsys * nx + nx * Jsys - Jn, MQ, Q, Jinv);
  make_rigid_consistent(rt.Kc1, nx * Jsys * nx - Jn * nx, MQ, Q, Jinv);
  make_rigid_consistent(rt.Kns1, Jsys * nx, MQ, Q, Jinv);
}

}  // namespace

RotatingTerms rotating_terms(const FEModel& fe, const Eigen::Vector3d& axis,
                             const Eigen::Vector3d& centre_ft, RotatingParts parts) {
  const bool matrices = parts == RotatingParts::All;
  const Structure& s = fe.structure;
  const int n = fe.dof();
  RotatingTerms rt;
  rt.axis = axis.normalized();
  rt.centre_ft = centre_ft;
  const Eigen::Matrix3d nx = skew(rt.axis), nxx = nx * nx;
  const Rotation rot{nx, nxx, matrices};
  if (matrices) {
    rt.G1 = Eigen::MatrixXd::Zero(n, n);
    rt.Kc1 = Eigen::MatrixXd::Zero(n, n);
    rt.Kns1 = Eigen::MatrixXd::Zero(n, n);
    rt.M_translational = Eigen::MatrixXd::Zero(n, n);
  }
  rt.Fa = Eigen::VectorXd::Zero(n);
  rt.Fcen = Eigen::VectorXd::Zero(n);
  for (const auto& e : s.elements) add_element_rotating(s, e, centre_ft, rot, rt);
  for (const auto& pm : s.point_masses)
    add_point_rotating(s, pm.node, pm.mass_slug, centre_ft, rot, rt);
  for (const auto& rb : s.rigid_bodies) {
    // The rigid bodies of the SCOLE model sit on their node (no CM offset).
    add_point_rotating(s, rb.node, rb.mass_slug, centre_ft, rot, rt);
    add_rigid_body_rotating(rb, rot, rt);
  }
  if (matrices) make_rotating_rigid_consistent(fe, nx, rt);
  return rt;
}

}  // namespace scole
