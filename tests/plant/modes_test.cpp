// Free-free eigen-analysis: convergence against Euler-Bernoulli theory, fine meshes, and the
// sparse shift-invert solver against the dense one.
#include "plant/modes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "plant/fem.hpp"
#include "plant/scole_model.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

scole::Material steel() { return {"steel", 4.176e9, 1.6128e9, 15.23}; }
const scole::TubeSection kSec{0.1, 0.01};
constexpr double kL = 10;

// A straight free tube along x of length L in n elements.
scole::Structure tube(int n) {
  scole::Structure s;
  s.materials["steel"] = steel();
  for (int i = 0; i <= n; ++i)
    s.nodes.push_back({"n" + std::to_string(i), Eigen::Vector3d(kL * i / n, 0, 0)});
  for (int i = 0; i < n; ++i)
    s.elements.push_back({"e" + std::to_string(i), i, i + 1, kSec, "steel"});
  return s;
}

// Free-free Euler-Bernoulli beam: w_n = (beta_n L)^2 sqrt(EI / (rho A L^4)), with beta_n L the
// roots of cos(bL) cosh(bL) = 1 (4.7300, 7.8532, 10.9956, 14.1372, ...), found here by Newton
// from (n + 1/2) pi to full precision (the printed four decimals would limit the check to 2e-5).
double free_free_beta_l(int mode) {
  double x = (mode + 1.5) * kPi;
  for (int it = 0; it < 50; ++it) {
    const double f = std::cos(x) * std::cosh(x) - 1;
    const double df = -std::sin(x) * std::cosh(x) + std::cos(x) * std::sinh(x);
    x -= f / df;
  }
  return x;
}

double eb_free_free_hz(int mode) {
  const double bl = free_free_beta_l(mode);
  const scole::Material m = steel();
  return bl * bl *
         std::sqrt(m.E_lbf_per_ft2 * kSec.I_ft4() / (m.rho_slug_per_ft3 * kSec.area_ft2())) /
         (kL * kL) / (2 * kPi);
}

TEST(FreeFreeTube, RootsAreTheTabulatedOnes) {
  const double printed[] = {4.7300, 7.8532, 10.9956, 14.1372};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(free_free_beta_l(i), printed[i], 5e-5) << i;
}

// Hermite cubic elements with consistent mass: the eigenvalue error falls as h^4, so each
// halving of the element length divides the frequency error by about 16. The order observed
// from successive refinements 16 -> 32 -> 64 elements is log2(e_n / e_2n): measured 3.73-3.98
// for the first four pairs (at 8 -> 16 the fourth pair is still pre-asymptotic, 1.9-4.5), so
// within 0.3 of 4.
TEST(FreeFreeTube, FrequenciesConvergeToEulerBernoulliAsH4) {
  const int meshes[] = {16, 32, 64};
  double err[3][4];
  for (int m = 0; m < 3; ++m) {
    const scole::ModalAnalysis ma = scole::modal_analysis(scole::assemble(tube(meshes[m])));
    for (int mode = 0; mode < 4; ++mode) {
      // Each bending frequency appears twice (two planes of an axisymmetric tube).
      const double f0 = ma.freq_hz(6 + 2 * mode), f1 = ma.freq_hz(7 + 2 * mode);
      EXPECT_NEAR(f0 / f1, 1.0, 1e-10) << "pair " << mode << " at " << meshes[m];
      err[m][mode] = f0 / eb_free_free_hz(mode) - 1;
      EXPECT_GT(err[m][mode], 0) << "a conforming mesh is too stiff, never too soft";
    }
  }
  for (int mode = 0; mode < 4; ++mode)
    for (int m = 0; m + 1 < 3; ++m) {
      const double order = std::log2(err[m][mode] / err[m + 1][mode]);
      EXPECT_NEAR(order, 4.0, 0.3)
          << "mode " << mode << ", " << meshes[m] << " -> " << meshes[m + 1] << " elements";
    }
  // At 16 elements the fourth pair is within 4.1e-4 of the theory (measured 4.01e-4), at 64
  // within 2e-6 (16^2 times less).
  EXPECT_LT(err[0][3], 4.1e-4);
  EXPECT_LT(err[2][3], 2e-6);
}

// A single free tube of 200 elements (1206 DOF): the rigid-body modes are six whatever the
// mesh, and both solvers give the beam's frequencies. Errors at h = L/200: the fourth pair's
// 2.61e-5 at 32 elements times (32/200)^4 = 1.7e-8, so below 3e-8. The solvers agree to 1e-9:
// round-off of the assembly (eps |K|, with |K| ~ 1e12 times the lowest eigenvalue at this
// mesh) moves the low eigenvalues by a few 1e-10, whichever solver is used.
TEST(FreeFreeTube, FineMeshBothSolvers) {
  const scole::FEModel fe = scole::assemble(tube(200));
  scole::ModalOptions dense, sparse;
  dense.solver = scole::EigenSolver::Dense;
  sparse.solver = scole::EigenSolver::Sparse;
  const scole::ModalAnalysis md = scole::modal_analysis(fe, 6 + 8, dense);
  const scole::ModalAnalysis ms = scole::modal_analysis(fe, 6 + 8, sparse);
  for (int mode = 0; mode < 4; ++mode)
    for (int j = 0; j < 2; ++j) {
      const int k = 6 + 2 * mode + j;
      EXPECT_NEAR(ms.freq_hz(k) / eb_free_free_hz(mode), 1.0, 3e-8) << "sparse " << k;
      EXPECT_NEAR(ms.freq_hz(k) / md.freq_hz(k), 1.0, 1e-9) << "dense " << k;
    }
  // Every elastic mode is M-orthogonal to the rigid ones and mass-normalized.
  const Eigen::MatrixXd G = ms.X.transpose() * fe.M * ms.X;
  EXPECT_LT((G - Eigen::MatrixXd::Identity(G.rows(), G.cols())).cwiseAbs().maxCoeff(), 1e-9);
}

// A tube grounded by a stiff spring at one end is not free-free: the null-space check of K
// against the rigid motions says so, whatever the solver.
TEST(FreeFreeTube, GroundedTubeIsRefused) {
  scole::FEModel fe = scole::assemble(tube(8));
  fe.K(0, 0) += 1e6;
  EXPECT_THROW(scole::modal_analysis(fe), std::runtime_error);
  scole::ModalOptions sparse;
  sparse.solver = scole::EigenSolver::Sparse;
  EXPECT_THROW(scole::modal_analysis(fe, 12, sparse), std::runtime_error);
}

// Two tubes joined by a link of negligible section (I ~ 1e-37 ft^4, A ~ 1e-18 ft^2): the second
// tube moves freely against the first, six more zero-frequency modes far below 1e-10 of the
// elastic scale. A mechanism, refused by both solvers.
TEST(FreeFreeTube, MechanismIsRefused) {
  scole::Structure s = tube(4);
  s.nodes.push_back({"m0", Eigen::Vector3d(kL + 1, 0, 0)});
  s.nodes.push_back({"m1", Eigen::Vector3d(2 * kL + 1, 0, 0)});
  s.elements.push_back({"tube2", 5, 6, kSec, "steel"});
  s.elements.push_back({"link", 4, 5, scole::TubeSection{1e-9, 4e-10}, "steel"});
  const scole::FEModel fe = scole::assemble(s);
  EXPECT_THROW(scole::modal_analysis(fe), std::runtime_error);
  scole::ModalOptions sparse;
  sparse.solver = scole::EigenSolver::Sparse;
  EXPECT_THROW(scole::modal_analysis(fe, 16, sparse), std::runtime_error);
}

// The SCOLE model at the mesh that was refused before (mast 80 elements, 12 per antenna tube):
// six rigid modes, and the sparse solver agrees with the dense one on the first ten, and with
// itself on the sparse assembly (whose entries differ from the dense ones only by the order of
// summation), to 1e-8: the round-off of assembly alone moves them by up to 1.3e-9 at this mesh.
TEST(ScoleFineMesh, SparseAgreesWithDense) {
  scole::ScoleParams p =
      scole::load_model_file(std::string(SCOLE_SOURCE_DIR) + "/models/scole.toml").params;
  p.mast_elements = 80;
  p.antenna_elements_per_tube = 12;
  const scole::FEModel fe = scole::assemble(scole::build_structure(p));
  scole::ModalOptions dense, sparse;
  dense.solver = scole::EigenSolver::Dense;
  sparse.solver = scole::EigenSolver::Sparse;
  const scole::ModalAnalysis md = scole::modal_analysis(fe, 16, dense);
  const scole::ModalAnalysis ms = scole::modal_analysis(fe, 16, sparse);
  const scole::ModalAnalysis mss =
      scole::modal_analysis(scole::assemble_sparse(scole::build_structure(p)), 16);
  for (int k = 6; k < 16; ++k) {
    EXPECT_NEAR(ms.freq_hz(k) / md.freq_hz(k), 1.0, 1e-8) << k;
    EXPECT_NEAR(ms.freq_hz(k) / mss.freq_hz(k), 1.0, 1e-8) << "sparse assembly";
  }
}

}  // namespace
