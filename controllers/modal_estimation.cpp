#include "controllers/modal_estimation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/text/number.hpp"

namespace scole {
namespace {

std::string shape(const Eigen::MatrixXd& X) {
  return std::to_string(X.rows()) + "x" + std::to_string(X.cols());
}

std::string list(const std::vector<Eigen::Index>& v) {
  std::string s = "{";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "}";
}

[[noreturn]] void bad(const char* fn, const std::string& name, const std::string& value,
                      const std::string& expected) {
  throw std::invalid_argument(std::string(fn) + ": " + name + " = " + value + "; expected " +
                              expected);
}

void require_finite(const char* fn, const char* name, const Eigen::MatrixXd& X) {
  if (!X.allFinite()) bad(fn, name, "(non-finite entries)", "finite entries");
}

void require_rank_tol(const char* fn, double tol) {
  if (!std::isfinite(tol) || !(tol > 0.0) || !(tol < 1.0)) {
    bad(fn, "rank_tol", num(tol), "a relative singular-value tolerance in (0, 1)");
  }
}

// Indices in [0, n), none repeated.
void require_indices(const char* fn, const char* name, const std::vector<Eigen::Index>& idx,
                     Eigen::Index n, const char* range_name) {
  std::vector<Eigen::Index> sorted = idx;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (sorted[i] < 0 || sorted[i] >= n) {
      bad(fn, name, list(idx),
          "indices in [0, " + std::to_string(n) + ") (" + range_name + "); " +
              std::to_string(sorted[i]) + " is out of range");
    }
    if (i > 0 && sorted[i] == sorted[i - 1]) {
      bad(fn, name, list(idx), "distinct indices; " + std::to_string(sorted[i]) + " repeats");
    }
  }
}

// Moore-Penrose pseudo-inverse by SVD: singular values <= tol * sigma_max are treated as 0.
Eigen::MatrixXd svd_pseudo_inverse(const Eigen::MatrixXd& B, double tol, Eigen::Index& rank) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(B, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double cut = sv.size() > 0 ? tol * sv(0) : 0.0;
  rank = 0;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(sv.size());
  for (Eigen::Index i = 0; i < sv.size(); ++i) {
    if (sv(i) > cut) {
      inv(i) = 1.0 / sv(i);
      ++rank;
    }
  }
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

}  // namespace

Eigen::MatrixXd select_rows(const Eigen::MatrixXd& X, const std::vector<Eigen::Index>& dofs) {
  require_indices("select_rows", "dofs", dofs, X.rows(), "rows of X");
  Eigen::MatrixXd B(static_cast<Eigen::Index>(dofs.size()), X.cols());
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    B.row(static_cast<Eigen::Index>(i)) = X.row(dofs[i]);
  }
  return B;
}

std::vector<Eigen::Index> complement_dofs(Eigen::Index N, const std::vector<Eigen::Index>& dofs) {
  if (N < 0) bad("complement_dofs", "N", std::to_string(N), "a DOF count >= 0");
  require_indices("complement_dofs", "dofs", dofs, N, "DOFs of the model");
  std::vector<bool> used(static_cast<std::size_t>(N), false);
  for (Eigen::Index i : dofs) used[static_cast<std::size_t>(i)] = true;
  std::vector<Eigen::Index> rest;
  for (Eigen::Index i = 0; i < N; ++i)
    if (!used[static_cast<std::size_t>(i)]) rest.push_back(i);
  return rest;
}

Eigen::MatrixXd modal_filter(const Eigen::MatrixXd& X, const Eigen::MatrixXd& M) {
  const char* fn = "modal_filter";
  if (M.rows() == 0 || M.rows() != M.cols()) bad(fn, "M", shape(M), "a nonempty square matrix");
  if (X.rows() != M.rows() || X.cols() == 0) {
    bad(fn, "X", shape(X), std::to_string(M.rows()) + " rows (the order of M), >= 1 column");
  }
  require_finite(fn, "X", X);
  require_finite(fn, "M", M);
  return X.transpose() * M;  // Eq. (51): u = X^T M x
}

Eigen::VectorXd distributed_actuation(const Eigen::MatrixXd& M, const Eigen::MatrixXd& X,
                                      const Eigen::VectorXd& f_c) {
  const char* fn = "distributed_actuation";
  const Eigen::MatrixXd XtM = modal_filter(X, M);  // validates X and M
  if (f_c.size() != X.cols()) {
    bad(fn, "f_c.size()", std::to_string(f_c.size()),
        std::to_string(X.cols()) + " (the modeled modes)");
  }
  require_finite(fn, "f_c", f_c);
  return XtM.transpose() * f_c;  // Eq. (50): F_c = M X f_c (M symmetric)
}

// ---- PseudoInverseEstimator -------------------------------------------------------------

PseudoInverseEstimator::PseudoInverseEstimator(const Eigen::MatrixXd& B_s, double rank_tol) {
  const char* fn = "PseudoInverseEstimator";
  if (B_s.rows() == 0 || B_s.cols() == 0) {
    bad(fn, "B_s", shape(B_s), "an s x c matrix with s, c >= 1");
  }
  require_finite(fn, "B_s", B_s);
  require_rank_tol(fn, rank_tol);
  pinv_ = svd_pseudo_inverse(B_s, rank_tol, rank_);  // B_s^+ of Eq. (54)
}

PseudoInverseEstimator PseudoInverseEstimator::from_sensor_dofs(
    const Eigen::MatrixXd& X, const std::vector<Eigen::Index>& sensor_dofs, double rank_tol) {
  return PseudoInverseEstimator(select_rows(X, sensor_dofs), rank_tol);  // Eq. (52)
}

Eigen::VectorXd PseudoInverseEstimator::estimate(const Eigen::VectorXd& x_s) const {
  const char* fn = "PseudoInverseEstimator::estimate";
  if (x_s.size() != sensors()) {
    bad(fn, "x_s.size()", std::to_string(x_s.size()), std::to_string(sensors()) + " sensors");
  }
  require_finite(fn, "x_s", x_s);
  return pinv_ * x_s;  // Eq. (54)
}

Eigen::MatrixXd PseudoInverseEstimator::observation_spillover(const Eigen::MatrixXd& B_ns) const {
  const char* fn = "PseudoInverseEstimator::observation_spillover";
  if (B_ns.cols() != modes()) {
    bad(fn, "B_ns", shape(B_ns), std::to_string(modes()) + " columns (the estimated modes)");
  }
  require_finite(fn, "B_ns", B_ns);
  return B_ns * pinv_;  // Eq. (55): x_ns = B_ns B_s^+ x_s
}

// ---- ProjectionActuation ----------------------------------------------------------------

ProjectionActuation::ProjectionActuation(const Eigen::MatrixXd& M, const Eigen::MatrixXd& X,
                                         const std::vector<Eigen::Index>& actuator_dofs)
    : dofs_(actuator_dofs) {
  const char* fn = "ProjectionActuation";
  const Eigen::MatrixXd MX = modal_filter(X, M).transpose();  // M X, N x n (M symmetric)
  if (actuator_dofs.empty()) bad(fn, "actuator_dofs", "{}", "at least one actuator DOF");
  require_indices(fn, "actuator_dofs", actuator_dofs, X.rows(), "DOFs of the model");
  P_ = select_rows(MX, actuator_dofs);  // Eq. (50) at the actuator DOFs only
}

Eigen::VectorXd ProjectionActuation::forces(const Eigen::VectorXd& f_c) const {
  const char* fn = "ProjectionActuation::forces";
  if (f_c.size() != P_.cols()) {
    bad(fn, "f_c.size()", std::to_string(f_c.size()),
        std::to_string(P_.cols()) + " (the modeled modes)");
  }
  require_finite(fn, "f_c", f_c);
  return P_ * f_c;  // Eq. (50), projected
}

// ---- InversionActuation -----------------------------------------------------------------

InversionActuation::InversionActuation(const Eigen::MatrixXd& X,
                                       const std::vector<Eigen::Index>& actuator_dofs,
                                       const std::vector<Eigen::Index>& controlled_modes,
                                       double rank_tol)
    : dofs_(actuator_dofs), modes_(controlled_modes) {
  const char* fn = "InversionActuation";
  if (X.rows() == 0 || X.cols() == 0) bad(fn, "X", shape(X), "an N x n modal matrix");
  require_finite(fn, "X", X);
  require_rank_tol(fn, rank_tol);
  if (actuator_dofs.empty()) bad(fn, "actuator_dofs", "{}", "at least one actuator DOF");
  require_indices(fn, "actuator_dofs", actuator_dofs, X.rows(), "DOFs of the model");
  const Eigen::Index n = X.cols();
  const auto c = static_cast<Eigen::Index>(controlled_modes.size());
  const auto p = static_cast<Eigen::Index>(actuator_dofs.size());
  if (c == 0) bad(fn, "controlled_modes", "{}", "at least one controlled mode");
  if (c > n) {
    bad(fn, "controlled_modes", list(controlled_modes),
        "at most the " + std::to_string(n) + " modeled modes; " + std::to_string(c) +
            " are controlled");
  }
  require_indices(fn, "controlled_modes", controlled_modes, n, "modeled modes");
  if (c > p) {
    bad(fn, "actuator_dofs", list(actuator_dofs),
        "at least as many actuators as controlled modes: " + std::to_string(p) +
            " actuators cannot realize the inversion for the " + std::to_string(c) + " modes " +
            list(controlled_modes));
  }
  B_a_ = select_rows(X, actuator_dofs);  // p x n, f = B_a^T F_a (Eq. 29b)
  Eigen::MatrixXd B_ac(p, c);
  for (Eigen::Index j = 0; j < c; ++j) B_ac.col(j) = B_a_.col(controlled_modes[j]);
  Eigen::Index rank = 0;
  T_ = svd_pseudo_inverse(B_ac.transpose(), rank_tol, rank);  // (B_ac^T)^+, p x c
  if (rank < c) {
    bad(fn, "actuator_dofs",
        list(actuator_dofs) +
            ", an actuator set that cannot realize the inversion: B_a^T "
            "restricted to the controlled modes " +
            list(controlled_modes) + " has rank " + std::to_string(rank) + " < " +
            std::to_string(c) + " (rank_tol " + num(rank_tol) + ")",
        "actuators whose mode rows have full rank for the controlled modes");
  }
}

Eigen::VectorXd InversionActuation::forces(const Eigen::VectorXd& f_c) const {
  const char* fn = "InversionActuation::forces";
  if (f_c.size() != T_.cols()) {
    bad(fn, "f_c.size()", std::to_string(f_c.size()),
        std::to_string(T_.cols()) + " (the controlled modes)");
  }
  require_finite(fn, "f_c", f_c);
  return T_ * f_c;  // minimum-norm F_a with B_ac^T F_a = f_c
}

Eigen::VectorXd InversionActuation::modal_forces(const Eigen::VectorXd& F_a) const {
  const char* fn = "InversionActuation::modal_forces";
  if (F_a.size() != B_a_.rows()) {
    bad(fn, "F_a.size()", std::to_string(F_a.size()), std::to_string(B_a_.rows()) + " actuators");
  }
  require_finite(fn, "F_a", F_a);
  return B_a_.transpose() * F_a;  // Eq. (29b) at the actuator DOFs
}

}  // namespace scole
