// Free-free eigen-analysis K x = w^2 M x, mass-normalized so that X^T M X = I and
// X^T K X = Lambda (Eq. 24d,e). The first six columns are the rigid-body modes (exact rigid
// motions: translations of the centre of mass, then rotations about its principal axes), the
// rest the elastic modes in ascending frequency.
//
// The rigid-body modes are not found by the eigen-solver: the six rigid motions are known, and
// the model is checked to leave them unstrained (K r = 0 to round-off of the product, entry by
// entry). The elastic modes are the eigenpairs in their M-orthogonal complement. A further
// zero-frequency mode (a mechanism) is an elastic eigenvalue below 1e-10 of the frequency scale
// of the low modes (the tenth elastic eigenvalue, or the last one computed): no criterion
// depends on the largest eigenvalue of the mesh.
//
// Two solvers: dense (every mode; LAPACK-style, its round-off in the low eigenvalues grows with
// the largest one, fine up to about a thousand DOF) and sparse shift-invert Lanczos (Spectra
// over a sparse LDL^T of K - sigma M, the lowest modes only, with a Sturm-sequence count that
// proves no mode below the highest one returned was missed).
#pragma once

#include <Eigen/Dense>

#include "plant/fem.hpp"

namespace scole {

struct ModalAnalysis {
  Eigen::VectorXd lambda;   // w^2 per column of X (rad^2/s^2); rigid ones as the solver found
  Eigen::VectorXd freq_hz;  // sign(lambda) sqrt(|lambda|) / 2 pi
  Eigen::MatrixXd X;        // dof x n_modes
  int n_rigid = 6;
  MassProperties mass;
  Eigen::Matrix3d principal_axes;  // columns, of the inertia about the centre of mass
  Eigen::Vector3d principal_inertia_slugft2;

  Eigen::VectorXd elastic_hz() const { return freq_hz.tail(freq_hz.size() - n_rigid); }
};

enum class EigenSolver {
  Auto,  // dense up to ModalOptions::dense_max_dof or when every mode is asked for, else sparse
  Dense,
  Sparse,
};

struct ModalOptions {
  EigenSolver solver = EigenSolver::Auto;
  int dense_max_dof = 1200;
  // Shift of the sparse solver (rad^2/s^2): below every eigenvalue, so that K - sigma M is
  // positive definite; near the low end so that the lowest modes separate quickly.
  double shift_rad2_per_s2 = -1.0;
  double tolerance = 1e-13;  // Lanczos convergence, relative to each Ritz value
};

// n_modes < 0: all (dense). Throws std::runtime_error if the model does not have exactly six
// rigid-body modes (a mechanism, or a structure that is not free-free).
ModalAnalysis modal_analysis(const FEModel& fe, int n_modes = -1, const ModalOptions& opt = {});
// modal_analysis(fe, n_modes, opt).mass, bit for bit, without the eigen-analysis.
MassProperties modal_mass_properties(const FEModel& fe, int n_modes = -1,
                                     const ModalOptions& opt = {});
// The lowest n_modes (rigid ones included) with the sparse solver; 7 <= n_modes <= dof - 1.
ModalAnalysis modal_analysis(const SparseFEModel& fe, int n_modes, const ModalOptions& opt = {});
// modal_analysis of the model read from `model_path`, every result finite; a failure is bad
// input: std::invalid_argument naming the file and the keys whose proportions decide it.
ModalAnalysis model_modal_analysis(const FEModel& fe, const std::string& model_path,
                                   int n_modes = -1);

}  // namespace scole
