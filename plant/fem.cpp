#include "plant/fem.hpp"

#include <cmath>

namespace scole {

using Mat12 = Eigen::Matrix<double, 12, 12>;

Mat12 beam_stiffness_local(const Material& mat, const TubeSection& s, double L) {
  const double E = mat.E_lbf_per_ft2, G = mat.G_lbf_per_ft2;
  const double A = s.area_ft2(), I = s.I_ft4(), J = s.J_ft4();
  Mat12 k = Mat12::Zero();
  auto put = [&](int i, int j, double v) {
    k(i, j) += v;
    if (i != j) k(j, i) += v;
  };
  // Axial and torsion.
  const double ea = E * A / L, gj = G * J / L;
  put(0, 0, ea);
  put(6, 6, ea);
  put(0, 6, -ea);
  put(3, 3, gj);
  put(9, 9, gj);
  put(3, 9, -gj);
  // Bending in the local x-y plane: v (1, 7), theta_z (5, 11).
  const double b = E * I / (L * L * L);
  put(1, 1, 12 * b);
  put(7, 7, 12 * b);
  put(1, 7, -12 * b);
  put(1, 5, 6 * L * b);
  put(1, 11, 6 * L * b);
  put(7, 5, -6 * L * b);
  put(7, 11, -6 * L * b);
  put(5, 5, 4 * L * L * b);
  put(11, 11, 4 * L * L * b);
  put(5, 11, 2 * L * L * b);
  // Bending in the local x-z plane: w (2, 8), theta_y (4, 10); theta_y = -dw/dx.
  put(2, 2, 12 * b);
  put(8, 8, 12 * b);
  put(2, 8, -12 * b);
  put(2, 4, -6 * L * b);
  put(2, 10, -6 * L * b);
  put(8, 4, 6 * L * b);
  put(8, 10, 6 * L * b);
  put(4, 4, 4 * L * L * b);
  put(10, 10, 4 * L * L * b);
  put(4, 10, 2 * L * L * b);
  return k;
}

Mat12 beam_mass_local(const Material& mat, const TubeSection& s, double L) {
  const double m = mat.rho_slug_per_ft3 * s.area_ft2() * L;
  const double jt = mat.rho_slug_per_ft3 * s.J_ft4() * L;  // polar mass moment of the element
  Mat12 k = Mat12::Zero();
  auto put = [&](int i, int j, double v) {
    k(i, j) += v;
    if (i != j) k(j, i) += v;
  };
  put(0, 0, m / 3);
  put(6, 6, m / 3);
  put(0, 6, m / 6);
  put(3, 3, jt / 3);
  put(9, 9, jt / 3);
  put(3, 9, jt / 6);
  const double c = m / 420;
  // x-y plane: v, theta_z.
  put(1, 1, 156 * c);
  put(7, 7, 156 * c);
  put(1, 7, 54 * c);
  put(1, 5, 22 * L * c);
  put(1, 11, -13 * L * c);
  put(7, 5, 13 * L * c);
  put(7, 11, -22 * L * c);
  put(5, 5, 4 * L * L * c);
  put(11, 11, 4 * L * L * c);
  put(5, 11, -3 * L * L * c);
  // x-z plane: w, theta_y (opposite sign of the coupling terms).
  put(2, 2, 156 * c);
  put(8, 8, 156 * c);
  put(2, 8, 54 * c);
  put(2, 4, -22 * L * c);
  put(2, 10, 13 * L * c);
  put(8, 4, -13 * L * c);
  put(8, 10, 22 * L * c);
  put(4, 4, 4 * L * L * c);
  put(10, 10, 4 * L * L * c);
  put(4, 10, -3 * L * L * c);
  return k;
}

Eigen::Matrix3d element_frame(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  const Eigen::Vector3d ex = (p2 - p1).normalized();
  // Any perpendicular pair serves for a tube (axisymmetric section); pick a stable reference.
  Eigen::Vector3d ref =
      std::abs(ex.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d ey = ref.cross(ex).normalized();
  const Eigen::Vector3d ez = ex.cross(ey);
  Eigen::Matrix3d R;
  R.row(0) = ex;
  R.row(1) = ey;
  R.row(2) = ez;
  return R;
}

namespace {

// Visits every 6x6 block of the global stiffness and mass contributions in assembly order:
// element blocks (node pairs), then point masses (diagonal entries), then rigid bodies.
template <typename ElementBlock, typename MassEntry, typename BodyBlock>
void for_each_contribution(const Structure& s, ElementBlock element_block, MassEntry mass_entry,
                           BodyBlock body_block) {
  for (const auto& e : s.elements) {
    const Eigen::Vector3d& p1 = s.nodes[e.n1].p_ft;
    const Eigen::Vector3d& p2 = s.nodes[e.n2].p_ft;
    const double L = (p2 - p1).norm();
    const Material& mat = s.materials.at(e.material);
    const Eigen::Matrix3d R = element_frame(p1, p2);
    Mat12 T = Mat12::Zero();
    for (int b = 0; b < 4; ++b) T.block<3, 3>(3 * b, 3 * b) = R;
    const Mat12 kg = T.transpose() * beam_stiffness_local(mat, e.section, L) * T;
    const Mat12 mg = T.transpose() * beam_mass_local(mat, e.section, L) * T;
    const int idx[2] = {6 * e.n1, 6 * e.n2};
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        element_block(idx[a], idx[b], kg.block<6, 6>(6 * a, 6 * b), mg.block<6, 6>(6 * a, 6 * b));
  }
  for (const auto& pm : s.point_masses)
    for (int d = 0; d < 3; ++d) mass_entry(6 * pm.node + d, pm.mass_slug);
  for (const auto& rb : s.rigid_bodies) {
    // Rigid body with CM at offset c from its node: M_node = [m I, -m c~; m c~, J + m c~^T c~].
    const Eigen::Vector3d& c = rb.cm_offset_ft;
    Eigen::Matrix3d cx;
    cx << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
    Eigen::Matrix<double, 6, 6> mb;
    mb.block<3, 3>(0, 0) = rb.mass_slug * Eigen::Matrix3d::Identity();
    mb.block<3, 3>(0, 3) = -rb.mass_slug * cx;
    mb.block<3, 3>(3, 0) = rb.mass_slug * cx;
    mb.block<3, 3>(3, 3) = rb.inertia_cm_slugft2 + rb.mass_slug * cx.transpose() * cx;
    body_block(6 * rb.node, mb);
  }
}

}  // namespace

FEModel assemble(const Structure& s) {
  s.validate();
  FEModel fe;
  fe.structure = s;
  const int n = s.dof();
  fe.M = Eigen::MatrixXd::Zero(n, n);
  fe.K = Eigen::MatrixXd::Zero(n, n);
  for_each_contribution(
      s,
      [&](int i, int j, const Eigen::Matrix<double, 6, 6>& k,
          const Eigen::Matrix<double, 6, 6>& m) {
        fe.K.block<6, 6>(i, j) += k;
        fe.M.block<6, 6>(i, j) += m;
      },
      [&](int i, double m) { fe.M(i, i) += m; },
      [&](int i, const Eigen::Matrix<double, 6, 6>& m) { fe.M.block<6, 6>(i, i) += m; });
  // Symmetrize exactly (the transformations leave round-off asymmetry of order 1e-16).
  fe.M = 0.5 * (fe.M + fe.M.transpose()).eval();
  fe.K = 0.5 * (fe.K + fe.K.transpose()).eval();
  return fe;
}

SparseFEModel assemble_sparse(const Structure& s) {
  s.validate();
  SparseFEModel fe;
  fe.structure = s;
  const int n = s.dof();
  std::vector<Eigen::Triplet<double>> kt, mt;
  kt.reserve(144 * s.elements.size());
  mt.reserve(144 * s.elements.size() + 36 * s.rigid_bodies.size() + 3 * s.point_masses.size());
  auto put = [](std::vector<Eigen::Triplet<double>>& t, int i, int j,
                const Eigen::Matrix<double, 6, 6>& b) {
    for (int c = 0; c < 6; ++c)
      for (int r = 0; r < 6; ++r)
        if (b(r, c) != 0) t.emplace_back(i + r, j + c, b(r, c));
  };
  for_each_contribution(
      s,
      [&](int i, int j, const Eigen::Matrix<double, 6, 6>& k,
          const Eigen::Matrix<double, 6, 6>& m) {
        put(kt, i, j, k);
        put(mt, i, j, m);
      },
      [&](int i, double m) { mt.emplace_back(i, i, m); },
      [&](int i, const Eigen::Matrix<double, 6, 6>& m) { put(mt, i, i, m); });
  fe.K.resize(n, n);
  fe.M.resize(n, n);
  fe.K.setFromTriplets(kt.begin(), kt.end());
  fe.M.setFromTriplets(mt.begin(), mt.end());
  const SparseFEModel::Matrix Kt = fe.K.transpose(), Mt = fe.M.transpose();
  fe.K = 0.5 * (fe.K + Kt);
  fe.M = 0.5 * (fe.M + Mt);
  return fe;
}

Eigen::MatrixXd rigid_body_modes(const Structure& s) {
  const int n = s.dof();
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, 6);
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const Eigen::Vector3d& p = s.nodes[i].p_ft;
    const int o = 6 * static_cast<int>(i);
    for (int d = 0; d < 3; ++d) {
      R(o + d, d) = 1.0;
      Eigen::Vector3d axis = Eigen::Vector3d::Unit(d);
      R.block<3, 1>(o, 3 + d) = axis.cross(p);  // u = theta x p
      R(o + 3 + d, 3 + d) = 1.0;
    }
  }
  return R;
}

namespace {
MassProperties mass_properties_from(const Eigen::Matrix<double, 6, 6>& mr) {
  MassProperties p;
  p.mass_slug = mr(0, 0);
  // mr(0:3, 3:6) = -m c~  (kinetic coupling of translation and rotation about the origin).
  const Eigen::Matrix3d S = mr.block<3, 3>(3, 0);  // = m c~
  p.cm_ft = Eigen::Vector3d(S(2, 1), S(0, 2), S(1, 0)) / p.mass_slug;
  p.inertia_origin_slugft2 = mr.block<3, 3>(3, 3);
  const Eigen::Vector3d& c = p.cm_ft;
  Eigen::Matrix3d cx;
  cx << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
  p.inertia_cm_slugft2 = p.inertia_origin_slugft2 - p.mass_slug * cx.transpose() * cx;
  return p;
}
}  // namespace

MassProperties mass_properties(const FEModel& m) {
  const Eigen::MatrixXd R = rigid_body_modes(m.structure);
  const Eigen::Matrix<double, 6, 6> mr = R.transpose() * m.M * R;
  return mass_properties_from(mr);
}

MassProperties mass_properties(const SparseFEModel& m) {
  const Eigen::MatrixXd R = rigid_body_modes(m.structure);
  const Eigen::MatrixXd MR = m.M * R;
  const Eigen::Matrix<double, 6, 6> mr = R.transpose() * MR;
  return mass_properties_from(mr);
}

Eigen::MatrixXd actuator_matrix(int dof, const std::vector<ActuatorSpec>& acts) {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(dof, static_cast<int>(acts.size()));
  for (size_t r = 0; r < acts.size(); ++r) {
    const int i = 6 * acts[r].node + acts[r].dir;
    if (acts[r].node < 0 || acts[r].dir < 0 || acts[r].dir > 5 || i >= dof)
      throw std::invalid_argument("actuator '" + acts[r].name + "': no such node or DOF");
    B(i, static_cast<int>(r)) = 1.0;
  }
  return B;
}

}  // namespace scole
