#include "plant/modes.hpp"

#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

namespace scole {

namespace {
constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kMechanismRatio = 1e-10;  // a zero-frequency mode, relative to lambda_ref
constexpr double kNullSpaceTol = 1e-9;     // |K r| against |K| |r|, entry by entry
using SpMat = Eigen::SparseMatrix<double>;

const char* rigid_name(int k) {
  static const char* n[6] = {"translation x0",    "translation y0",    "translation z0",
                             "rotation about x0", "rotation about y0", "rotation about z0"};
  return n[k];
}

// The six rigid motions leave the structure unstrained: every entry of K r is round-off of the
// sum that forms it, i.e. small against the same sum of magnitudes |K| |r|. A support, a spring
// to ground or a wrong element matrix fails here, whatever the mesh.
template <typename Mat>
void check_rigid_null_space(const Mat& K, const Eigen::MatrixXd& R0) {
  const Eigen::MatrixXd KR = K * R0;
  const Eigen::MatrixXd scale = K.cwiseAbs() * R0.cwiseAbs();
  for (int k = 0; k < 6; ++k)
    for (Eigen::Index i = 0; i < KR.rows(); ++i)
      if (std::abs(KR(i, k)) > kNullSpaceTol * scale(i, k)) {
        std::ostringstream os;
        os << "the structure has fewer than 6 zero-frequency modes, expected 6 (free-free): the "
              "rigid-body "
           << rigid_name(k) << " strains DOF " << i << " (|K r| = " << std::abs(KR(i, k))
           << " against |K| |r| = " << scale(i, k) << ")";
        throw std::runtime_error(os.str());
      }
}

// Exact rigid-body modes about the centre of mass along its principal axes, mass-normalized.
Eigen::MatrixXd rigid_modes(const Structure& s, ModalAnalysis& r) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pe(r.mass.inertia_cm_slugft2);
  r.principal_axes = pe.eigenvectors();
  r.principal_inertia_slugft2 = pe.eigenvalues();
  const Eigen::MatrixXd R0 = rigid_body_modes(s);  // about the origin
  Eigen::MatrixXd Xr(R0.rows(), 6);
  for (int d = 0; d < 3; ++d) Xr.col(d) = R0.col(d) / std::sqrt(r.mass.mass_slug);
  const Eigen::Vector3d& c = r.mass.cm_ft;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = r.principal_axes.col(k);
    // rotation about e through c = rotation about e through the origin - translation e x c
    Eigen::VectorXd v = R0.middleCols(3, 3) * e - R0.leftCols(3) * e.cross(c);
    Xr.col(3 + k) = v / std::sqrt(r.principal_inertia_slugft2(k));
  }
  return Xr;
}

// Elastic mode k (column 6 + k of r.X) from a solver's vector: M-orthogonalized against the
// exact rigid modes (removes the solver's round-off component along them), renormalized, the
// sign fixed so that the largest entry is positive (a reproducible orientation), and its
// eigenvalue the Rayleigh quotient (second-order accurate in v).
template <typename Mat>
void put_elastic(ModalAnalysis& r, int col, Eigen::VectorXd v, const Mat& M, const Mat& K,
                 const Eigen::MatrixXd& Xr, const Eigen::MatrixXd& MXr) {
  v -= Xr * (MXr.transpose() * v);
  v /= std::sqrt(v.dot(M * v));
  Eigen::Index imax;
  v.cwiseAbs().maxCoeff(&imax);
  if (v(imax) < 0) v = -v;
  r.X.col(col) = v;
  r.lambda(col) = v.dot(K * v);
}

// A further zero-frequency mode beyond the six rigid ones: an elastic eigenvalue negligible
// against the frequency scale of the low modes (the tenth elastic eigenvalue or the last one).
void check_mechanisms(const ModalAnalysis& r) {
  const int n_el = static_cast<int>(r.lambda.size()) - 6;
  if (n_el < 1) return;
  const double ref = std::abs(r.lambda(6 + std::min(n_el, 10) - 1));
  int extra = 0;
  while (extra < n_el && std::abs(r.lambda(6 + extra)) <= kMechanismRatio * ref) ++extra;
  if (extra > 0)
    throw std::runtime_error("the structure has " + std::to_string(6 + extra) +
                             " zero-frequency modes, expected 6 (free-free): a mechanism or a "
                             "part that falls apart");
}

void finish(ModalAnalysis& r) {
  const int n = static_cast<int>(r.lambda.size());
  r.freq_hz.resize(n);
  for (int k = 0; k < n; ++k)
    r.freq_hz(k) = (r.lambda(k) < 0 ? -1.0 : 1.0) * std::sqrt(std::abs(r.lambda(k))) / kTwoPi;
}

ModalAnalysis dense_analysis(const FEModel& fe, int n_modes) {
  const int n = fe.dof();
  ModalAnalysis r;
  r.mass = mass_properties(fe);
  check_rigid_null_space(fe.K, rigid_body_modes(fe.structure));
  const Eigen::MatrixXd Xr = rigid_modes(fe.structure, r);
  const Eigen::MatrixXd MXr = fe.M * Xr;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(fe.K, fe.M);
  if (es.info() != Eigen::Success)
    throw std::runtime_error("eigen-analysis failed (mass matrix not positive definite?)");
  const Eigen::VectorXd& ev = es.eigenvalues();
  const Eigen::MatrixXd& V = es.eigenvectors();

  // Which computed eigenvectors are the rigid motions: the six with the largest share in the
  // span of the exact rigid modes (|Xr^T M v|^2, 1 for a rigid one, 0 for an elastic one).
  // On fine meshes the solver's zero eigenvalues carry round-off of order eps times the
  // largest one and may sort among the elastic ones; their vectors still tell them apart.
  const Eigen::VectorXd share = (MXr.transpose() * V).colwise().squaredNorm().transpose();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return share(a) > share(b); });
  std::vector<int> rigid(order.begin(), order.begin() + 6);
  std::sort(rigid.begin(), rigid.end());
  for (int k : rigid)
    if (!(share(k) > 0.5))
      throw std::runtime_error("the dense eigen-solver cannot separate the rigid-body modes at " +
                               std::to_string(n) +
                               " DOF (round-off of the largest eigenvalue): use the sparse solver");
  std::vector<int> elastic;
  for (int k = 0; k < n; ++k)
    if (!std::binary_search(rigid.begin(), rigid.end(), k)) elastic.push_back(k);

  r.X.resize(n, n_modes);
  r.lambda.resize(n_modes);
  const int nr = std::min(6, n_modes);
  r.X.leftCols(nr) = Xr.leftCols(nr);
  for (int k = 0; k < nr; ++k) r.lambda(k) = ev(rigid[k]);
  for (int k = 6; k < n_modes; ++k) put_elastic(r, k, V.col(elastic[k - 6]), fe.M, fe.K, Xr, MXr);
  check_mechanisms(r);
  finish(r);
  return r;
}

// (K - sigma M)^{-1} z followed by the M-orthogonal projection away from the deflated modes D
// (the rigid ones, and elastic ones found already): on that complement the operator is
// (K - sigma M)^{-1} M, on D zero, so the Lanczos iteration never sees the deflated modes.
class ShiftInvertDeflated {
 public:
  using Scalar = double;
  ShiftInvertDeflated(const SpMat& K, const SpMat& M, const Eigen::MatrixXd& D,
                      const Eigen::MatrixXd& MD)
      : K_(K), M_(M), D_(D), MD_(MD) {}
  Eigen::Index rows() const { return K_.rows(); }
  Eigen::Index cols() const { return K_.cols(); }
  void set_shift(double sigma) {
    const SpMat A = K_ - sigma * M_;
    ldlt_.compute(A);
    if (ldlt_.info() != Eigen::Success)
      throw std::runtime_error("sparse eigen-analysis: K - sigma M could not be factored");
  }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    y = ldlt_.solve(x);
    y -= D_ * (MD_.transpose() * y);
  }

 private:
  const SpMat& K_;
  const SpMat& M_;
  const Eigen::MatrixXd& D_;
  const Eigen::MatrixXd& MD_;
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
};

// Number of eigenvalues of K x = lambda M x below c (Sylvester's law of inertia: the negative
// pivots of an LDL^T of K - c M).
int count_below(const SpMat& K, const SpMat& M, double c) {
  const SpMat A = K - c * M;
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Eigen::AMDOrdering<int>> f(A);
  if (f.info() != Eigen::Success)
    throw std::runtime_error("sparse eigen-analysis: the Sturm count could not factor K - c M");
  return static_cast<int>((f.vectorD().array() < 0).count());
}

// The eigenpairs the Lanczos passes have found, in the order found.
struct FoundModes {
  std::vector<double> lam;
  std::vector<Eigen::VectorXd> vec;
};

// The indices of `lam` in ascending order of the eigenvalue.
std::vector<int> ascending(const std::vector<double>& lam) {
  std::vector<int> idx(lam.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return lam[a] < lam[b]; });
  return idx;
}

// One shift-invert Lanczos run for nev modes on the M-orthogonal complement of D; the modes
// found are appended to f.
void lanczos_pass(const SparseFEModel& fe, const Eigen::MatrixXd& D, const Eigen::MatrixXd& MD,
                  int nev, int ncv, const ModalOptions& opt, FoundModes& f) {
  ShiftInvertDeflated op(fe.K, fe.M, D, MD);
  Spectra::SparseSymMatProd<double> bop(fe.M);
  Spectra::SymGEigsShiftSolver<ShiftInvertDeflated, Spectra::SparseSymMatProd<double>,
                               Spectra::GEigsMode::ShiftInvert>
      eigs(op, bop, nev, ncv, opt.shift_rad2_per_s2);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, 10000, opt.tolerance,
               Spectra::SortRule::SmallestAlge);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw std::runtime_error("sparse eigen-analysis did not converge (" + std::to_string(nev) +
                             " modes at " + std::to_string(fe.dof()) + " DOF)");
  const Eigen::VectorXd ev = eigs.eigenvalues();
  const Eigen::MatrixXd V = eigs.eigenvectors();
  for (Eigen::Index k = 0; k < ev.size(); ++k) {
    f.lam.push_back(ev(k));
    f.vec.push_back(V.col(k));
  }
}

// How many elastic modes below the wanted ones are still missing. The Sturm count at the
// middle of the gap above the wanted modes proves that none below was missed (a degenerate
// pair's second vector, which a single Krylov sequence need not contain).
int missing_modes(const SparseFEModel& fe, const FoundModes& f, int want) {
  const std::vector<double>& lam = f.lam;
  const std::vector<int> idx = ascending(lam);
  const int top = std::min<int>(want, static_cast<int>(idx.size())) - 1;
  const double hi = lam[idx[top]];
  const double cut = top + 1 < static_cast<int>(idx.size()) ? 0.5 * (hi + lam[idx[top + 1]])
                                                            : hi * (1 + 1e-6) + 1e-12;
  int below = 0;
  for (double l : lam) below += l < cut;
  const int sturm = count_below(fe.K, fe.M, cut) - 6;
  if (sturm < below)
    throw std::runtime_error("sparse eigen-analysis: " + std::to_string(below) +
                             " modes found below the Sturm cut, which counts " +
                             std::to_string(sturm));
  int missing = sturm - below;
  if (static_cast<int>(lam.size()) < want) missing = std::max(missing, want - (int)lam.size());
  return missing;
}

// D: the rigid modes Xr and every mode found, M-orthonormalized; MD = M D.
void deflate_found(const SparseFEModel& fe, const Eigen::MatrixXd& Xr, const Eigen::MatrixXd& MXr,
                   const FoundModes& f, Eigen::MatrixXd& D, Eigen::MatrixXd& MD) {
  const std::vector<Eigen::VectorXd>& vec = f.vec;
  D.conservativeResize(fe.dof(), 6 + static_cast<Eigen::Index>(vec.size()));
  for (size_t k = 0; k < vec.size(); ++k) {
    Eigen::VectorXd v = vec[k] - Xr * (MXr.transpose() * vec[k]);
    for (size_t j = 0; j < k; ++j) v -= D.col(6 + j) * (D.col(6 + j).dot(fe.M * v));
    D.col(6 + k) = v / std::sqrt(v.dot(fe.M * v));
  }
  MD = fe.M * D;
}

ModalAnalysis sparse_analysis(const SparseFEModel& fe, int n_modes, const ModalOptions& opt) {
  const int n = fe.dof();
  if (n_modes < 7 || n_modes > n - 1)
    throw std::invalid_argument("sparse eigen-analysis: " + std::to_string(n_modes) +
                                " modes asked for, expected 7 to " + std::to_string(n - 1));
  ModalAnalysis r;
  r.mass = mass_properties(fe);
  check_rigid_null_space(fe.K, rigid_body_modes(fe.structure));
  const Eigen::MatrixXd Xr = rigid_modes(fe.structure, r);
  const Eigen::MatrixXd MXr = fe.M * Xr;
  const int want = n_modes - 6;
  const int margin = std::min(4, n - n_modes);  // modes beyond the wanted: the Sturm cut's gap

  FoundModes found;
  Eigen::MatrixXd D = Xr, MD = MXr;
  int missing = want + margin;
  for (int pass = 0; pass < 4 && missing > 0; ++pass) {
    const int free_dim = n - static_cast<int>(D.cols());
    const int nev = std::min(missing, free_dim - 1);
    const int ncv = std::min(free_dim, std::max(2 * nev + 1, nev + 20));
    if (nev < 1) break;
    lanczos_pass(fe, D, MD, nev, ncv, opt, found);
    missing = missing_modes(fe, found, want);
    if (missing > 0) {
      // Deflate everything found and look again.
      deflate_found(fe, Xr, MXr, found, D, MD);
      missing += margin;
    }
  }
  if (missing > 0 || static_cast<int>(found.lam.size()) < want)
    throw std::runtime_error("sparse eigen-analysis: modes still missing after four passes");

  const std::vector<int> idx = ascending(found.lam);
  r.X.resize(n, n_modes);
  r.lambda.resize(n_modes);
  r.X.leftCols(6) = Xr;
  for (int k = 0; k < 6; ++k) r.lambda(k) = Xr.col(k).dot(fe.K * Xr.col(k));
  for (int k = 0; k < want; ++k) put_elastic(r, 6 + k, found.vec[idx[k]], fe.M, fe.K, Xr, MXr);
  check_mechanisms(r);
  finish(r);
  return r;
}

SparseFEModel to_sparse(const FEModel& fe) {
  SparseFEModel s;
  s.structure = fe.structure;
  s.M = fe.M.sparseView();
  s.K = fe.K.sparseView();
  return s;
}

}  // namespace

namespace {
// Whether modal_analysis(fe, n_modes, opt) takes the sparse solver; n_modes as it clamps it.
bool takes_sparse(const FEModel& fe, int& n_modes, const ModalOptions& opt) {
  const int n = fe.dof();
  if (n_modes < 0 || n_modes > n) n_modes = n;
  return opt.solver == EigenSolver::Sparse ||
         (opt.solver == EigenSolver::Auto && n > opt.dense_max_dof && n_modes < n);
}
}  // namespace

ModalAnalysis modal_analysis(const FEModel& fe, int n_modes, const ModalOptions& opt) {
  if (takes_sparse(fe, n_modes, opt)) return sparse_analysis(to_sparse(fe), n_modes, opt);
  return dense_analysis(fe, n_modes);
}

MassProperties modal_mass_properties(const FEModel& fe, int n_modes, const ModalOptions& opt) {
  if (takes_sparse(fe, n_modes, opt)) return mass_properties(to_sparse(fe));
  return mass_properties(fe);
}

ModalAnalysis modal_analysis(const SparseFEModel& fe, int n_modes, const ModalOptions& opt) {
  return sparse_analysis(fe, n_modes, opt);
}

ModalAnalysis model_modal_analysis(const FEModel& fe, const std::string& model_path, int n_modes) {
  const std::string keys =
      " (from the masses and stiffnesses of the model: 'materials.*.E_lbf_per_ft2', "
      "'materials.*.G_lbf_per_ft2', 'materials.*.rho_slug_per_ft3', 'shuttle.mass_slug', "
      "'shuttle.plate_length_x_ft', 'shuttle.plate_width_y_ft', 'mast.length_ft', "
      "'mast.outer_diameter_ft', 'mast.wall_ft', 'mast.elements', 'antenna.tube_length_ft', "
      "'antenna.outer_diameter_ft', 'antenna.wall_ft', 'antenna.elements_per_tube', "
      "'joints.mast_tip_mass_slug', 'joints.hub_mass_slug', 'extra_mass', 'extra_tube')";
  ModalAnalysis r;
  try {
    r = modal_analysis(fe, n_modes);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(model_path + ": " + e.what() + keys);
  }
  if (!r.lambda.allFinite() || !r.freq_hz.allFinite() || !r.X.allFinite())
    throw std::invalid_argument(model_path + ": the eigen-analysis gives non-finite modes" + keys);
  return r;
}

}  // namespace scole
