// Element and eigen-analysis checks against closed-form beam theory.
#include "plant/fem.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "plant/modes.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

scole::Material steel() { return {"steel", 4.176e9, 1.6128e9, 15.23}; }

// A straight tube along x of length L in n elements, node 0 at the origin.
scole::Structure tube(int n, double L, const scole::TubeSection& sec) {
  scole::Structure s;
  s.materials["steel"] = steel();
  for (int i = 0; i <= n; ++i)
    s.nodes.push_back({"n" + std::to_string(i), Eigen::Vector3d(L * i / n, 0, 0)});
  for (int i = 0; i < n; ++i)
    s.elements.push_back({"e" + std::to_string(i), i, i + 1, sec, "steel"});
  return s;
}

// Frequencies (Hz) of the tube clamped at node 0: drop node 0's six DOF.
std::vector<double> cantilever_hz(int n, double L, const scole::TubeSection& sec) {
  const scole::FEModel fe = scole::assemble(tube(n, L, sec));
  const int m = fe.dof() - 6;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(fe.K.bottomRightCorner(m, m),
                                                               fe.M.bottomRightCorner(m, m));
  std::vector<double> f;
  for (int i = 0; i < m; ++i) f.push_back(std::sqrt(es.eigenvalues()(i)) / (2 * kPi));
  return f;
}

const scole::TubeSection kSec{0.1, 0.01};

// Euler-Bernoulli cantilever: w_n = (beta_n L)^2 sqrt(EI / (rho A L^4)), beta_n L the roots of
// cos(bL) cosh(bL) = -1: 1.875104069, 4.694091133, 7.854757438.
double eb_cantilever_hz(int mode, double L) {
  static const double bl[] = {1.875104069, 4.694091133, 7.854757438};
  const scole::Material m = steel();
  return bl[mode] * bl[mode] *
         std::sqrt(m.E_lbf_per_ft2 * kSec.I_ft4() / (m.rho_slug_per_ft3 * kSec.area_ft2())) /
         (L * L) / (2 * kPi);
}

TEST(Beam, CantileverMatchesEulerBernoulli) {
  const double L = 10;
  const std::vector<double> f = cantilever_hz(10, L, kSec);
  // Each bending frequency appears twice (two planes, axisymmetric tube), so modes 0,1 -> first.
  for (int mode = 0; mode < 3; ++mode) {
    const double expected = eb_cantilever_hz(mode, L);
    // Hermite cubic elements converge as h^4: with 10 elements the third mode is within 0.1 %;
    // the issue asks for 0.5 %.
    EXPECT_NEAR(f[2 * mode] / expected, 1.0, 5e-3) << "mode " << mode;
    EXPECT_NEAR(f[2 * mode + 1] / expected, 1.0, 5e-3) << "mode " << mode;
  }
}

TEST(Beam, MeshConvergenceIsMonotoneAndFourthOrder) {
  const double L = 10;
  const double exact = eb_cantilever_hz(1, L);  // second bending mode
  std::vector<double> err;
  for (int n : {1, 2, 4, 8, 16}) {
    const std::vector<double> f = cantilever_hz(n, L, kSec);
    err.push_back((f[2] - exact) / exact);
  }
  for (size_t i = 0; i + 1 < err.size(); ++i) {
    EXPECT_GT(err[i], 0) << "consistent-mass FE frequencies are upper bounds";
    EXPECT_LT(err[i + 1], err[i]);
  }
  // Halving h divides the error by about 2^4 = 16 in the asymptotic range (n = 4 -> 8 -> 16).
  EXPECT_GT(err[2] / err[3], 10.0);
  EXPECT_GT(err[3] / err[4], 12.0);
}

TEST(Beam, AxialAndTorsionalCantileverFrequencies) {
  // Clamped-free rod: f_1 = (1/4L) sqrt(E/rho) axial, (1/4L) sqrt(G/rho) torsion (J_polar mass =
  // rho J). 40 linear elements: error ~ (pi/2/40)^2/24 relative ~ 6e-5.
  const double L = 10;
  const std::vector<double> f = cantilever_hz(40, L, kSec);
  const scole::Material m = steel();
  const double axial = std::sqrt(m.E_lbf_per_ft2 / m.rho_slug_per_ft3) / (4 * L);
  const double torsion = std::sqrt(m.G_lbf_per_ft2 / m.rho_slug_per_ft3) / (4 * L);
  auto has = [&](double target) {
    for (double x : f)
      if (std::abs(x / target - 1) < 1e-3) return true;
    return false;
  };
  EXPECT_TRUE(has(axial)) << axial;
  EXPECT_TRUE(has(torsion)) << torsion;
}

TEST(Beam, FreeFreeTubeHasSixRigidModesThenEulerBernoulli) {
  const double L = 10;
  const scole::FEModel fe = scole::assemble(tube(16, L, kSec));
  const scole::ModalAnalysis ma = scole::modal_analysis(fe);
  // Free-free: beta L = 4.730040745.
  const scole::Material m = steel();
  const double expected =
      4.730040745 * 4.730040745 *
      std::sqrt(m.E_lbf_per_ft2 * kSec.I_ft4() / (m.rho_slug_per_ft3 * kSec.area_ft2())) / (L * L) /
      (2 * kPi);
  for (int i = 0; i < 6; ++i) EXPECT_LT(std::abs(ma.freq_hz(i)), 1e-3);
  EXPECT_NEAR(ma.freq_hz(6) / expected, 1.0, 1e-3);
  EXPECT_NEAR(ma.freq_hz(7) / expected, 1.0, 1e-3);
}

TEST(Beam, ElementMatricesAreSymmetricAndRigidMotionIsStrainFree) {
  const auto k = scole::beam_stiffness_local(steel(), kSec, 2.0);
  const auto m = scole::beam_mass_local(steel(), kSec, 2.0);
  EXPECT_LT((k - k.transpose()).norm(), 1e-9 * k.norm());
  EXPECT_LT((m - m.transpose()).norm(), 1e-15 * m.norm());
  // Rigid rotation about z by a small angle: v = x theta, theta_z = theta at both ends.
  Eigen::Matrix<double, 12, 1> rot = Eigen::Matrix<double, 12, 1>::Zero();
  rot(5) = rot(11) = 1.0;
  rot(7) = 2.0;  // v2 = L * theta
  EXPECT_LT((k * rot).norm(), 1e-9 * k.norm());
  // The same about y: w = -x theta_y.
  rot.setZero();
  rot(4) = rot(10) = 1.0;
  rot(8) = -2.0;
  EXPECT_LT((k * rot).norm(), 1e-9 * k.norm());
  // Rigid translation carries the element mass: 1^T M_uu 1 = rho A L.
  Eigen::Matrix<double, 12, 1> tr = Eigen::Matrix<double, 12, 1>::Zero();
  tr(1) = tr(7) = 1.0;
  EXPECT_NEAR(tr.dot(m * tr), steel().rho_slug_per_ft3 * kSec.area_ft2() * 2.0, 1e-15);
}

TEST(Modes, MechanismIsRejected) {
  // Two tubes joined only through a node that a third, separate tube does not touch falls apart.
  scole::Structure s = tube(2, 4, kSec);
  s.nodes.push_back({"loose", Eigen::Vector3d(0, 5, 0)});
  try {
    scole::assemble(s);
    FAIL() << "a structure with a loose node was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'loose'"), std::string::npos) << e.what();
  }
}

}  // namespace
