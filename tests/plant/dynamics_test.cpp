// The maneuvering flexible-body plant: rotating-frame terms, energy, quasi-modal vs full order.
#include "plant/dynamics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "plant/fem.hpp"
#include "plant/modes.hpp"
#include "plant/rotating.hpp"
#include "plant/scole_model.hpp"

namespace {

struct Fixture {
  scole::FEModel fe;
  scole::ModalAnalysis ma;
  explicit Fixture(int refine = 0) {
    scole::ScoleParams p =
        scole::load_model_file(std::string(SCOLE_SOURCE_DIR) + "/models/scole.toml").params;
    if (refine > 0) {
      p.antenna_elements_per_tube = refine;
      p.mast_elements = refine;
    }
    fe = scole::assemble(scole::build_structure(p));
    ma = scole::modal_analysis(fe);
  }
};

scole::ForceProfile constant_profile(int n, double dt, const Eigen::VectorXd& F) {
  scole::ForceProfile p;
  p.F_start = F;
  p.Fc_applied = Eigen::VectorXd::Zero(n);
  p.a_per_s = Eigen::VectorXd::Zero(n);
  p.b = Eigen::VectorXd::Zero(n);
  p.dt_s = dt;
  return p;
}

// The maneuver of a 30 deg roll at 20 ft-lb about x through the centre of mass, as the
// reference motion of the plant (bang-bang, continuous switching).
scole::ReferenceMotion roll(double I, double theta = M_PI / 6, double M = 20.0) {
  const double alpha = M / I, T = 2 * std::sqrt(theta * I / M);
  scole::ReferenceMotion r;
  r.theta_ddot = [=](double t) { return t < 0 || t >= T ? 0.0 : (t < T / 2 ? alpha : -alpha); };
  r.theta_dot = [=](double t) {
    if (t <= 0 || t >= T) return 0.0;
    return t < T / 2 ? alpha * t : alpha * (T - t);
  };
  r.breakpoints_s = {T / 2, T};
  return r;
}

TEST(Rotating, TranslationalMassEqualsConsistentMassWithoutTorsionalInertia) {
  Fixture f(1);
  const scole::RotatingTerms rt =
      scole::rotating_terms(f.fe, Eigen::Vector3d::UnitX(), f.ma.mass.cm_ft);
  // The assembled M = int rho A Phi^T Phi (Gauss, exact) + rho J torsion terms + the plate's
  // inertia. Remove the latter two by hand and compare.
  Eigen::MatrixXd M = f.fe.M;
  const scole::Structure& s = f.fe.structure;
  for (const auto& e : s.elements) {
    const auto& mat = s.materials.at(e.material);
    const double L = (s.nodes[e.n2].p_ft - s.nodes[e.n1].p_ft).norm();
    const double jt = mat.rho_slug_per_ft3 * e.section.J_ft4() * L;
    const Eigen::Vector3d ax = (s.nodes[e.n2].p_ft - s.nodes[e.n1].p_ft) / L;
    const Eigen::Matrix3d P = ax * ax.transpose();
    M.block<3, 3>(6 * e.n1 + 3, 6 * e.n1 + 3) -= jt / 3 * P;
    M.block<3, 3>(6 * e.n2 + 3, 6 * e.n2 + 3) -= jt / 3 * P;
    M.block<3, 3>(6 * e.n1 + 3, 6 * e.n2 + 3) -= jt / 6 * P;
    M.block<3, 3>(6 * e.n2 + 3, 6 * e.n1 + 3) -= jt / 6 * P;
  }
  for (const auto& rb : s.rigid_bodies)
    M.block<3, 3>(6 * rb.node + 3, 6 * rb.node + 3) -= rb.inertia_cm_slugft2;
  EXPECT_LT((rt.M_translational - M).cwiseAbs().maxCoeff(), 1e-12 * M.cwiseAbs().maxCoeff());
}

TEST(Rotating, TangentialLoadIsMassTimesRigidRotationField) {
  Fixture f;
  const Eigen::Vector3d n = Eigen::Vector3d(1, 0.3, -0.2).normalized();
  const Eigen::Vector3d c = f.ma.mass.cm_ft;
  const scole::RotatingTerms rt = scole::rotating_terms(f.fe, n, c);
  // n x r is a rigid rotation field, which the Hermite shapes represent exactly with nodal
  // translations n x (p_i - c) and rotations n; so int rho Phi^T n~ r = M_t v (+ J n on the
  // rigid body), independently of the quadrature.
  Eigen::VectorXd v = Eigen::VectorXd::Zero(f.fe.dof());
  for (size_t i = 0; i < f.fe.structure.nodes.size(); ++i) {
    v.segment<3>(6 * i) = n.cross(f.fe.structure.nodes[i].p_ft - c);
    v.segment<3>(6 * i + 3) = n;
  }
  Eigen::VectorXd expected = rt.M_translational * v;
  for (const auto& rb : f.fe.structure.rigid_bodies)
    expected.segment<3>(6 * rb.node + 3) += rb.inertia_cm_slugft2 * n;
  EXPECT_LT((rt.Fa - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff());
  // Gyroscopic matrix skew-symmetric (the rigid-body correction keeps it so).
  EXPECT_LT((rt.G1 + rt.G1.transpose()).cwiseAbs().maxCoeff(), 1e-12 * rt.G1.cwiseAbs().maxCoeff());
  // (The centrifugal and Euler terms on the rigid rotations are checked against the
  // linearized Euler equations in RigidRotationsObeyTheLinearizedEulerEquations.)
}

TEST(Rotating, RigidRotationsObeyTheLinearizedEulerEquations) {
  Fixture f;
  const Eigen::Vector3d n = Eigen::Vector3d(1, 0.2, 0.1).normalized(), c = f.ma.mass.cm_ft;
  const scole::RotatingTerms rt = scole::rotating_terms(f.fe, n, c);
  const Eigen::MatrixXd R = scole::rigid_body_modes(f.fe.structure);
  Eigen::MatrixXd Q(f.fe.dof(), 3);
  for (int d = 0; d < 3; ++d) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(d);
    Q.col(d) = R.middleCols(3, 3) * e - R.leftCols(3) * e.cross(c);
  }
  const Eigen::Matrix3d J = Q.transpose() * f.fe.M * Q;
  auto sk = [](const Eigen::Vector3d& v) {
    Eigen::Matrix3d m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
  };
  const Eigen::Matrix3d nx = sk(n), Jn = sk(J * n);
  // Euler's equations linearized about the spin n: a rigid perturbation of the spin angle
  // itself has no stiffness (J n~ n = 0 and the rest vanish along n).
  const Eigen::Matrix3d Kc = Q.transpose() * rt.Kc1 * Q, Kn = Q.transpose() * rt.Kns1 * Q;
  const Eigen::Matrix3d G = Q.transpose() * rt.G1 * Q;
  const double s = J.norm();
  EXPECT_LT((Kc - (nx * J * nx - Jn * nx)).norm(), 1e-9 * s);
  EXPECT_LT((Kn - J * nx).norm(), 1e-9 * s);
  EXPECT_LT((G - (J * nx + nx * J - Jn)).norm(), 1e-9 * s);
  EXPECT_LT(std::abs(n.dot(Kc * n)), 1e-9 * s);
  // Elastic modes are untouched: M-orthogonal to Q, they see no correction.
  const Eigen::VectorXd xe = f.ma.X.col(7);
  EXPECT_LT((Q.transpose() * f.fe.M * xe).norm(), 1e-9);
}

TEST(Rotating, ResultantOfInertialLoadIsRigidBodyEquation) {
  Fixture f;
  const Eigen::Vector3d n = Eigen::Vector3d::UnitX(), c = f.ma.mass.cm_ft;
  const scole::RotatingTerms rt = scole::rotating_terms(f.fe, n, c);
  // Sum of forces of Fa about c: n x (sum m r) = 0 (r from the centre of mass); the moment
  // about c is I n minus the tubes' torsional inertia (left out of these terms).
  const Eigen::MatrixXd R = scole::rigid_body_modes(f.fe.structure);
  const Eigen::Vector3d force = R.leftCols(3).transpose() * rt.Fa;
  EXPECT_LT(force.norm(), 1e-12 * f.ma.mass.mass_slug);
  Eigen::Vector3d moment;
  for (int d = 0; d < 3; ++d) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(d);
    const Eigen::VectorXd rot = R.middleCols(3, 3) * e - R.leftCols(3) * e.cross(c);
    moment(d) = rot.dot(rt.Fa);
  }
  const Eigen::Vector3d In = f.ma.mass.inertia_cm_slugft2 * n;
  EXPECT_LT((moment - In).norm(), 1e-5 * In.norm())
      << moment.transpose() << " vs " << In.transpose();
}

// Relative energy drift over 5 s of free vibration at rest, quasi-modal (15 modes).
double energy_drift(double rtol, double atol) {
  Fixture f;
  const int dof = f.fe.dof();
  scole::PlantOptions opt;
  opt.modes = 15;
  opt.rtol = rtol;
  opt.atol = atol;
  const scole::RotatingTerms rt =
      scole::rotating_terms(f.fe, Eigen::Vector3d::UnitX(), f.ma.mass.cm_ft);
  scole::Plant plant(f.fe, f.ma, rt, opt, Eigen::MatrixXd::Zero(dof, 1), Eigen::VectorXd::Zero(dof),
                     Eigen::VectorXd::Zero(dof), scole::ReferenceMotion::rest());
  // Start in a mix of the elastic modes kept.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(dof), v = Eigen::VectorXd::Zero(dof);
  for (int r = 6; r < 15; ++r) {
    x += 1e-3 * f.ma.X.col(r);
    v += 1e-3 * std::sqrt(f.ma.lambda(r)) * f.ma.X.col(r) * (r % 2 ? 1 : -1);
  }
  plant.set_state(x, v);
  const double E0 = plant.output().energy_total;
  EXPECT_GT(E0, 0);
  double worst = 0;
  for (int k = 0; k < 500; ++k) {
    plant.advance(constant_profile(1, 0.01, Eigen::VectorXd::Zero(1)));
    worst = std::max(worst, std::abs(plant.output().energy_total - E0) / E0);
  }
  return worst;
}

TEST(Plant, AtRestWithoutInputConservesEnergyToTheIntegratorTolerance) {
  // No damping and no input: the energy changes only by integration error, which shrinks
  // with the tolerance. 5 s is ~170 periods of the highest kept mode (77 Hz); the global error
  // grows with the number of steps, hence a bound a few hundred times the local tolerance.
  const double coarse = energy_drift(1e-8, 1e-10);
  const double fine = energy_drift(1e-11, 1e-14);
  EXPECT_LT(coarse, 1e-4);
  EXPECT_LT(fine, 1e-7);
  EXPECT_LT(fine, coarse / 10);
}

TEST(Plant, FullOrderAtRestConservesEnergy) {
  Fixture f(1);
  const int dof = f.fe.dof();
  scole::PlantOptions opt;
  opt.order = scole::PlantOrder::Full;
  opt.modes = 15;
  opt.rtol = 1e-10;
  opt.atol = 1e-13;
  const scole::RotatingTerms rt =
      scole::rotating_terms(f.fe, Eigen::Vector3d::UnitX(), f.ma.mass.cm_ft);
  scole::Plant plant(f.fe, f.ma, rt, opt, Eigen::MatrixXd::Zero(dof, 1), Eigen::VectorXd::Zero(dof),
                     Eigen::VectorXd::Zero(dof), scole::ReferenceMotion::rest());
  Eigen::VectorXd x = 1e-3 * (f.ma.X.col(6) + f.ma.X.col(8));
  plant.set_state(x, Eigen::VectorXd::Zero(dof));
  const double E0 = plant.output().energy_total;
  for (int k = 0; k < 200; ++k) plant.advance(constant_profile(1, 0.01, Eigen::VectorXd::Zero(1)));
  // BDF is dissipative, but for modes 100 times slower than the step limit it keeps energy to
  // about the tolerance times the number of periods (~10 periods of 4 Hz in 2 s).
  EXPECT_NEAR(plant.output().energy_total / E0, 1.0, 1e-5);
}

TEST(Plant, QuasiModalWithEveryModeEqualsFullOrder) {
  Fixture f(1);  // 1 element per tube: 60 DOF, so all modes are affordable
  const int dof = f.fe.dof();
  const Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  const scole::RotatingTerms rt = scole::rotating_terms(f.fe, n, f.ma.mass.cm_ft);
  const double I = n.dot(f.ma.mass.inertia_cm_slugft2 * n);
  // Shuttle torque realization: a moment about x at the shuttle (node 0); the difference from
  // the distributed inertial load drives the elastic modes.
  Eigen::VectorXd Va = Eigen::VectorXd::Zero(dof), Vc = Eigen::VectorXd::Zero(dof);
  Va(3) = I;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(dof, 1);
  B(6 * f.fe.structure.node_index("hub") + 1, 0) = 1.0;
  scole::PlantOptions qm, full;
  qm.modes = dof;
  qm.stiff = true;
  qm.rtol = full.rtol = 1e-9;
  qm.atol = full.atol = 1e-12;
  full.order = scole::PlantOrder::Full;
  full.modes = dof;
  scole::Plant a(f.fe, f.ma, rt, qm, B, Va, Vc, roll(I, M_PI / 6, 60.0));
  scole::Plant b(f.fe, f.ma, rt, full, B, Va, Vc, roll(I, M_PI / 6, 60.0));
  Eigen::VectorXd F(1);
  double scale = 0, diff = 0;
  for (int k = 0; k < 120; ++k) {  // 1.2 s: through the acceleration and the switch
    F(0) = 0.1 * std::sin(0.05 * k);
    scole::ForceProfile p = constant_profile(1, 0.01, F);
    a.advance(p);
    b.advance(p);
    const auto oa = a.output(), ob = b.output();
    scale = std::max(scale, ob.x.cwiseAbs().maxCoeff());
    diff = std::max(diff, (oa.x - ob.x).cwiseAbs().maxCoeff());
  }
  ASSERT_GT(scale, 1e-4);
  // Same equations in another basis: agreement to the integrators' tolerance (1e-10 relative,
  // accumulated over 120 steps).
  EXPECT_LT(diff, 1e-6 * scale) << diff << " of " << scale;
}

TEST(Plant, ExponentialFullOrderMatchesCvodeThroughAManeuver) {
  Fixture f(1);  // 60 DOF: CVODE's BDF affordable over the whole maneuver
  const int dof = f.fe.dof();
  const Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  const scole::RotatingTerms rt = scole::rotating_terms(f.fe, n, f.ma.mass.cm_ft);
  const double I = n.dot(f.ma.mass.inertia_cm_slugft2 * n);
  // Shuttle torque realization (the elastic modes are driven) and two Eq. 27 actuators.
  Eigen::VectorXd Va = Eigen::VectorXd::Zero(dof), Vc = Eigen::VectorXd::Zero(dof);
  Va(3) = I;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(dof, 2);
  B(6 * f.fe.structure.node_index("hub") + 1, 0) = 1.0;
  B(6 * f.fe.structure.node_index("mast_tip") + 2, 1) = 1.0;
  scole::PlantOptions cv, ex;
  cv.order = ex.order = scole::PlantOrder::Full;
  cv.full_integrator = scole::FullOrderIntegrator::Cvode;
  cv.rtol = 1e-10;
  cv.atol = 1e-13;
  // A 30 deg roll at 60 ft-lb: about 1.4 s, with the switch inside an interval.
  const auto ref = roll(I, M_PI / 6, 60.0);
  scole::Plant a(f.fe, f.ma, rt, cv, B, Va, Vc, ref);
  scole::Plant b(f.fe, f.ma, rt, ex, B, Va, Vc, ref);
  scole::ForceProfile p;
  p.dt_s = 0.01;
  p.a_per_s = Eigen::Vector2d(-10, -10);
  p.b = Eigen::Vector2d(10, 10);
  Eigen::VectorXd F = Eigen::VectorXd::Zero(2);
  double scale = 0, diff = 0, e_diff = 0, e_scale = 0;
  for (int k = 0; k < 120; ++k) {  // 1.2 s: through the acceleration and the switch
    p.F_start = F;
    p.Fc_applied = Eigen::Vector2d(0.1 * std::sin(0.1 * k), 0.05 * std::cos(0.07 * k));
    a.advance(p);
    b.advance(p);
    F = p.force_at(p.dt_s);
    const auto oa = a.output(), ob = b.output();
    scale = std::max(scale, oa.x.cwiseAbs().maxCoeff());
    diff = std::max(diff, (oa.x - ob.x).cwiseAbs().maxCoeff());
    e_scale = std::max(e_scale, oa.energy_total);
    e_diff = std::max(e_diff, std::abs(oa.energy_total - ob.energy_total));
  }
  ASSERT_GT(scale, 1e-3);
  // Four evaluations a step, fixed steps of 0.01 s: the modes' frequencies cost nothing; the
  // switch cuts one interval in two.
  EXPECT_EQ(b.rhs_evaluations(), 4 * b.internal_steps());
  EXPECT_EQ(b.internal_steps(), 121);
  std::cout << "exponential against CVODE: x " << diff / scale << ", energy " << e_diff / e_scale
            << " (relative)\n";
  // CVODE at rtol 1e-10 against a fourth-order method whose error scales with
  // (h ||n||)^4, h ||n|| ~ 0.01 x 2 theta_dot ~ 0.02: agreement to ~1e-7 of the response.
  EXPECT_LT(diff, 1e-6 * scale) << diff << " of " << scale;
  EXPECT_LT(e_diff, 1e-6 * e_scale) << e_diff << " of " << e_scale;
}

TEST(Plant, DistributedManeuverLeavesElasticEnergyNearZeroShuttleTorqueExcitesIt) {
  Fixture f;
  const int dof = f.fe.dof();
  const Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  const scole::RotatingTerms rt = scole::rotating_terms(f.fe, n, f.ma.mass.cm_ft);
  const double I = n.dot(f.ma.mass.inertia_cm_slugft2 * n);
  scole::PlantOptions opt;
  const Eigen::MatrixXd B = Eigen::MatrixXd::Zero(dof, 1);
  // A slow maneuver: 10 deg at 1 ft-lb (rate far below the first frequency).
  const auto ref = roll(I, M_PI / 18, 1.0);
  // Distributed Eq. (22): each point's mass times its rigid-body acceleration. The tangential
  // part is built here from the rigid rotation field (M_t (n x r), J n: independent of the
  // plant's quadrature), the centripetal part is the plant's own.
  Eigen::VectorXd v = Eigen::VectorXd::Zero(dof);
  for (size_t i = 0; i < f.fe.structure.nodes.size(); ++i) {
    v.segment<3>(6 * i) = n.cross(f.fe.structure.nodes[i].p_ft - f.ma.mass.cm_ft);
    v.segment<3>(6 * i + 3) = n;
  }
  Eigen::VectorXd Va = rt.M_translational * v;
  for (const auto& rb : f.fe.structure.rigid_bodies)
    Va.segment<3>(6 * rb.node + 3) += rb.inertia_cm_slugft2 * n;
  scole::Plant dist(f.fe, f.ma, rt, opt, B, Va, rt.Fcen, ref);
  // Shuttle torque: the same moment about x, all of it at the shuttle.
  Eigen::VectorXd Vs = Eigen::VectorXd::Zero(dof);
  Vs(3) = I;
  scole::Plant shut(f.fe, f.ma, rt, opt, B, Vs, Eigen::VectorXd::Zero(dof), ref);
  double e_dist = 0, e_shut = 0;
  for (int k = 0; k < 1500; ++k) {
    dist.advance(constant_profile(1, 0.01, Eigen::VectorXd::Zero(1)));
    shut.advance(constant_profile(1, 0.01, Eigen::VectorXd::Zero(1)));
    e_dist = std::max(e_dist, dist.output().energy_elastic);
    e_shut = std::max(e_shut, shut.output().energy_elastic);
  }
  EXPECT_GT(e_shut, 1e-6);
  EXPECT_LT(e_dist, 1e-12 * e_shut);
}

}  // namespace

namespace {

TEST(Plant, ExactSteppingWhereCoefficientsAreConstantMatchesCvode) {
  Fixture f;
  const int dof = f.fe.dof();
  const scole::RotatingTerms rt =
      scole::rotating_terms(f.fe, Eigen::Vector3d::UnitX(), f.ma.mass.cm_ft);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(dof, 3);
  B(6 * f.fe.structure.node_index("hub") + 1, 0) = 1.0;
  B(6 * f.fe.structure.node_index("shuttle") + 3, 1) = 1.0;
  B(6 * f.fe.structure.node_index("mast_tip") + 0, 2) = 1.0;
  scole::PlantOptions cv, ex;
  cv.rtol = 1e-11;
  cv.atol = 1e-14;
  ex.exact_when_constant = true;
  scole::Plant a(f.fe, f.ma, rt, cv, B, Eigen::VectorXd::Zero(dof), Eigen::VectorXd::Zero(dof),
                 scole::ReferenceMotion::rest());
  scole::Plant b(f.fe, f.ma, rt, ex, B, Eigen::VectorXd::Zero(dof), Eigen::VectorXd::Zero(dof),
                 scole::ReferenceMotion::rest());
  // Eq. 27 profiles with changing commands, one actuator ideal (a = 0, constant force).
  scole::ForceProfile p;
  p.dt_s = 0.01;
  p.a_per_s = Eigen::Vector3d(-10, 0, -25);
  p.b = Eigen::Vector3d(10, 0, 25);
  Eigen::VectorXd F = Eigen::VectorXd::Zero(3);
  double scale = 0, diff = 0;
  for (int k = 0; k < 300; ++k) {
    p.F_start = F;
    p.Fc_applied = Eigen::Vector3d(0.1 * std::sin(0.1 * k), 0.0, 0.05 * std::cos(0.07 * k));
    p.F_start(1) = k < 50 ? 0.2 : 0.0;
    a.advance(p);
    b.advance(p);
    F = p.force_at(p.dt_s);
    scale = std::max(scale, a.output().x.cwiseAbs().maxCoeff());
    diff = std::max(diff, (a.output().x - b.output().x).cwiseAbs().maxCoeff());
  }
  EXPECT_EQ(b.exact_steps(), 300);
  EXPECT_EQ(b.rhs_evaluations(), 0);
  ASSERT_GT(scale, 1e-5);
  // CVODE at rtol 1e-11 against the exact solution: agreement to ~1e-8 of the response.
  EXPECT_LT(diff, 1e-7 * scale) << diff << " of " << scale;
}

}  // namespace

namespace {

TEST(Rotating, GravityGradientGivesTheRigidBodyLibrationStiffness) {
  Fixture f;
  const Eigen::Vector3d c = f.ma.mass.cm_ft;
  const scole::GravityGradientBasis g = scole::gravity_gradient_basis(f.fe, c);
  const double w2 = 1.3e-6;                            // (orbital rate)^2 in a low orbit, 1/s^2
  const Eigen::Vector3d e = Eigen::Vector3d::UnitZ();  // local vertical along z0
  const auto P = scole::dyad_entries(e);
  Eigen::MatrixXd K = -w2 * g.K_I;
  for (int j = 0; j < 6; ++j) K += 3 * w2 * P(j) * g.K[j];
  K = -K;  // K_gg = -w^2 (3 sum P_j K_j - K_I)
  const Eigen::MatrixXd R = scole::rigid_body_modes(f.fe.structure);
  const Eigen::Matrix3d& I = f.ma.mass.inertia_cm_slugft2;
  auto rot = [&](int d) {
    const Eigen::Vector3d a = Eigen::Vector3d::Unit(d);
    return Eigen::VectorXd(R.middleCols(3, 3) * a - R.leftCols(3) * a.cross(c));
  };
  // Rigid body in orbit, vertical along z: V = (3 w^2 / 2)[(Iyy - Izz) bx^2 + (Ixx - Izz) by^2]
  // for small rotations about the centre of mass; none about the vertical (round-off bound).
  EXPECT_NEAR(rot(0).dot(K * rot(0)) / (3 * w2 * (I(1, 1) - I(2, 2))), 1.0, 1e-9);
  EXPECT_NEAR(rot(1).dot(K * rot(1)) / (3 * w2 * (I(0, 0) - I(2, 2))), 1.0, 1e-9);
  EXPECT_LT(std::abs(rot(2).dot(K * rot(2))), 1e-9 * 3 * w2 * I(2, 2));
  // Translation of the centre of mass: the tidal force stretches along the vertical
  // (-2 w^2 m) and compresses across it (+w^2 m).
  const double m = f.ma.mass.mass_slug;
  EXPECT_NEAR(R.col(2).dot(K * R.col(2)) / (-2 * w2 * m), 1.0, 1e-12);
  EXPECT_NEAR(R.col(0).dot(K * R.col(0)) / (w2 * m), 1.0, 1e-12);
}

TEST(Plant, GravityGradientOptionPerturbsTheRunSlightly) {
  Fixture f;
  const int dof = f.fe.dof();
  const scole::RotatingTerms rt =
      scole::rotating_terms(f.fe, Eigen::Vector3d::UnitX(), f.ma.mass.cm_ft);
  scole::PlantOptions off, on;
  on.orbit_rate2_per_s2 = 1.3e-6;
  on.local_vertical = Eigen::Vector3d(0, 0.6, 0.8);
  scole::Plant a(f.fe, f.ma, rt, off, Eigen::MatrixXd::Zero(dof, 1), Eigen::VectorXd::Zero(dof),
                 Eigen::VectorXd::Zero(dof), scole::ReferenceMotion::rest());
  scole::Plant b(f.fe, f.ma, rt, on, Eigen::MatrixXd::Zero(dof, 1), Eigen::VectorXd::Zero(dof),
                 Eigen::VectorXd::Zero(dof), scole::ReferenceMotion::rest());
  for (int k = 0; k < 100; ++k) {
    a.advance(constant_profile(1, 0.01, Eigen::VectorXd::Zero(1)));
    b.advance(constant_profile(1, 0.01, Eigen::VectorXd::Zero(1)));
  }
  // Zero gravity at rest: nothing moves. In orbit the gravity-gradient torque on the tilted
  // structure starts a slow rotation: theta ~ 3 w^2 (I_a - I_b) sin cos / I t^2 / 2 ~ 1e-7 rad.
  EXPECT_EQ(a.output().x.cwiseAbs().maxCoeff(), 0.0);
  const double moved = b.output().x.cwiseAbs().maxCoeff();
  EXPECT_GT(moved, 1e-9);
  EXPECT_LT(moved, 1e-4);
}

}  // namespace
