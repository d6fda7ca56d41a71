#include "modes.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace scole {

namespace {
constexpr double kTwoPi = 6.283185307179586476925;
}

ModalAnalysis model_modal_analysis(const FEModel& fe, const std::string& model_path) {
  const std::string keys =
      " (from the masses and stiffnesses of the model: 'materials.*.E_lbf_per_ft2', "
      "'materials.*.G_lbf_per_ft2', 'materials.*.rho_slug_per_ft3', 'shuttle.mass_slug', "
      "'shuttle.plate_length_x_ft', 'shuttle.plate_width_y_ft', 'mast.length_ft', "
      "'mast.outer_diameter_ft', 'mast.wall_ft', 'mast.elements', 'antenna.tube_length_ft', "
      "'antenna.outer_diameter_ft', 'antenna.wall_ft', 'antenna.elements_per_tube', "
      "'joints.mast_tip_mass_slug', 'joints.hub_mass_slug', 'extra_mass', 'extra_tube')";
  ModalAnalysis r;
  try {
    r = modal_analysis(fe);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(model_path + ": " + e.what() + keys);
  }
  if (!r.lambda.allFinite() || !r.freq_hz.allFinite() || !r.X.allFinite())
    throw std::invalid_argument(model_path + ": the eigen-analysis gives non-finite modes" + keys);
  return r;
}

ModalAnalysis modal_analysis(const FEModel& fe, int n_modes) {
  const int n = fe.dof();
  if (n_modes < 0 || n_modes > n) n_modes = n;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(fe.K, fe.M);
  if (es.info() != Eigen::Success)
    throw std::runtime_error("eigen-analysis failed (mass matrix not positive definite?)");
  ModalAnalysis r;
  r.mass = mass_properties(fe);
  const Eigen::VectorXd& ev = es.eigenvalues();

  // Rigid-body modes: the eigenvalues below a threshold far beneath any elastic one. The
  // threshold is relative to the largest eigenvalue (round-off of the solver is ~eps * max).
  const double tol = std::max(1e-10 * std::abs(ev(n - 1)), 1e-8);
  int n_zero = 0;
  while (n_zero < n && std::abs(ev(n_zero)) < tol) ++n_zero;
  if (n_zero != 6)
    throw std::runtime_error("the structure has " + std::to_string(n_zero) +
                             " zero-frequency modes, expected 6 (free-free): a mechanism or a "
                             "part that falls apart");

  // Exact rigid-body modes about the centre of mass along its principal axes, mass-normalized.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pe(r.mass.inertia_cm_slugft2);
  r.principal_axes = pe.eigenvectors();
  r.principal_inertia_slugft2 = pe.eigenvalues();
  const Eigen::MatrixXd R0 = rigid_body_modes(fe.structure);  // about the origin
  Eigen::MatrixXd Xr(n, 6);
  for (int d = 0; d < 3; ++d) Xr.col(d) = R0.col(d) / std::sqrt(r.mass.mass_slug);
  const Eigen::Vector3d& c = r.mass.cm_ft;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = r.principal_axes.col(k);
    // rotation about e through c = rotation about e through the origin - translation e x c
    Eigen::VectorXd v = R0.middleCols(3, 3) * e - R0.leftCols(3) * e.cross(c);
    Xr.col(3 + k) = v / std::sqrt(r.principal_inertia_slugft2(k));
  }

  r.X.resize(n, n_modes);
  r.lambda.resize(n_modes);
  const int nr = std::min(6, n_modes);
  r.X.leftCols(nr) = Xr.leftCols(nr);
  for (int k = 0; k < nr; ++k) r.lambda(k) = ev(k);
  // Elastic modes: M-orthogonalize against the exact rigid ones (removes the solver's
  // round-off component along them) and renormalize.
  const Eigen::MatrixXd MXr = fe.M * Xr;
  for (int k = 6; k < n_modes; ++k) {
    Eigen::VectorXd v = es.eigenvectors().col(k);
    v -= Xr * (MXr.transpose() * v);
    v /= std::sqrt(v.dot(fe.M * v));
    // Fix the sign so that the largest entry is positive (reproducible orientation).
    Eigen::Index imax;
    v.cwiseAbs().maxCoeff(&imax);
    if (v(imax) < 0) v = -v;
    r.X.col(k) = v;
    r.lambda(k) = v.dot(fe.K * v);  // Rayleigh quotient: second-order accurate in v
  }
  r.freq_hz.resize(n_modes);
  for (int k = 0; k < n_modes; ++k)
    r.freq_hz(k) = (r.lambda(k) < 0 ? -1.0 : 1.0) * std::sqrt(std::abs(r.lambda(k))) / kTwoPi;
  return r;
}

}  // namespace scole
