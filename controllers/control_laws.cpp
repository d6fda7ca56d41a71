#include "controllers/control_laws.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/text/number.hpp"

// Derivation of the closed form of natural control (Eq. 37-42), checked here once.
//
// Write K = [[k1,k2,k3],[k2,k4,k5],[k3,k5,k6]] (Eq. 38), c = b^2 / R, and A, b~, Q of
// Eq. 33 and 36. Eq. 37 reads (K A + A^T K) + Q = (1/R) K b~ b~^T K = c [k3 k5 k6]^T [k3 k5 k6];
// entry by entry:
//   (1,1)  2 a w^2 k3 + q          = c k3^2
//   (1,2)  k1 - w^2 k3 + a w^2 k5  = c k3 k5
//   (1,3)  k2 + a k3 + a w^2 k6    = c k3 k6
//   (2,2)  2 (k2 - w^2 k5) + 1     = c k5^2
//   (2,3)  k4 + a k5 + k3 - w^2 k6 = c k5 k6
//   (3,3)  2 (k5 + a k6)           = c k6^2
// (1,1) gives c k3 = a w^2 +- d, d = sqrt(a^2 w^4 + q c): Eq. 41a takes +, the only sign that
// makes the constant term of Eq. 45, c k3 - a w^2 = +-d, positive (Hurwitz). (3,3) is Eq. 41c.
// (1,3) gives k2; with it and 41c, (2,2) becomes (the a w^2 k6 terms cancel)
//   -(c^3/4) k6^4 + a c^2 k6^3 - c (a^2 + w^2) k6^2 + 2 c k3 k6 + 1 - 2 a k3 = 0,
// and dividing by -2 d gives exactly
//   C4 = c^3/(8d) = b^6/(8 d R^3),  C3 = -a c^2/(2d) = -a b^4/(2 d R^2),
//   C2 = c (w^2 + a^2)/(2d),  C1 = -c k3/d = -(d + a w^2)/d,  C0 = (a k3 - 1/2)/d,
// which are the printed Eq. 42b-f: the transcription of Eq. 42 is right.
//
// Numerics. In x = c k6 = b g3 the quartic times -4/c is
//   x^4 - 4 a x^3 + 4 (a^2 + w^2) x^2 - 8 e x + 4 (2 a e - c) = 0,   e = c k3 = a w^2 + d,
// which avoids the wide range of the C_i. For a < 0 and a^2 w^4 >> q c (high elastic modes,
// small q) e = a w^2 + d cancels catastrophically; e = q c / (d - a w^2) is the same number
// without cancellation, and then no coefficient above suffers cancellation. The stabilizing
// root is simple; it is also the largest real root, as the stabilizing solution of a Riccati
// equation is its maximal symmetric solution (k6 = e3^T K e3 is largest).

namespace scole {
namespace {

[[noreturn]] void bad(const char* fn, const std::string& name, const std::string& value,
                      const std::string& expected) {
  throw std::invalid_argument(std::string(fn) + ": " + name + " = " + value + "; expected " +
                              expected);
}

void require_finite(const char* fn, const char* name, double v) {
  if (!std::isfinite(v)) bad(fn, name, num(v), "a finite number");
}
void require_nonnegative(const char* fn, const char* name, double v) {
  if (!std::isfinite(v) || !(v >= 0.0)) bad(fn, name, num(v), "a finite number >= 0");
}
void require_positive(const char* fn, const char* name, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) bad(fn, name, num(v), "a finite number > 0");
}
void require_negative(const char* fn, const char* name, double v, const char* why) {
  if (!std::isfinite(v) || !(v < 0.0)) {
    bad(fn, name, num(v), std::string("a finite number < 0 (") + why + ")");
  }
}
void require_nonzero(const char* fn, const char* name, double v) {
  if (!std::isfinite(v) || v == 0.0) bad(fn, name, num(v), "a finite nonzero number");
}

void check_natural_inputs(const char* fn, double omega, double a, double b, double q, double R) {
  require_nonnegative(fn, "omega", omega);
  require_finite(fn, "a", a);
  require_nonzero(fn, "b", b);
  if (!std::isfinite(q) || !(q > 0.0)) {
    bad(fn, "q", num(q),
        "a finite weight > 0 (Eq. 36: q = omega^2 for elastic modes, user-chosen for rigid "
        "ones)");
  }
  require_positive(fn, "R", R);
}

// The scalars of the closed form: w2 = w^2, c = b^2/R, d (Eq. 42a), e = c k3 (Eq. 41a) and
// x = c k6 = b g3, the stabilizing root of Eq. 41b.
struct NaturalParts {
  double w2 = 0.0, c = 0.0, d = 0.0, e = 0.0, x = 0.0;
};

// Horner evaluation of p(x) = sum_i coef[i] x^i and its derivative.
void horner(const std::vector<double>& coef, double x, double& p, double& dp) {
  p = 0.0;
  dp = 0.0;
  for (std::size_t i = coef.size(); i-- > 0;) {
    dp = dp * x + p;
    p = p * x + coef[i];
  }
}

// Real roots of the monic polynomial sum_i coef[i] x^i (coef.back() == 1): eigenvalues of the
// companion matrix of the polynomial scaled by sigma (so that its coefficients are <= 1),
// Newton-polished on the unscaled polynomial.
std::vector<double> real_roots_monic(const std::vector<double>& coef) {
  const int n = static_cast<int>(coef.size()) - 1;
  double sigma = 0.0;
  for (int i = 0; i < n; ++i) {
    sigma = std::max(sigma, std::pow(std::fabs(coef[i]), 1.0 / (n - i)));
  }
  if (sigma == 0.0) sigma = 1.0;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) C(0, i) = -coef[n - 1 - i] / std::pow(sigma, i + 1);
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(C, false);
  std::vector<double> roots;
  for (int i = 0; i < n; ++i) {
    const std::complex<double> lam = es.eigenvalues()(i);
    if (std::fabs(lam.imag()) > 1e-6 * std::max(std::abs(lam), 1e-300)) continue;
    double x = sigma * lam.real();
    double p, dp;
    horner(coef, x, p, dp);
    for (int it = 0; it < 30 && p != 0.0 && dp != 0.0; ++it) {
      const double xn = x - p / dp;
      double pn, dpn;
      horner(coef, xn, pn, dpn);
      if (!(std::fabs(pn) < std::fabs(p))) break;  // at the rounding floor
      x = xn;
      p = pn;
      dp = dpn;
    }
    roots.push_back(x);
  }
  return roots;
}

NaturalParts natural_parts(const char* fn, double omega, double a, double b, double q, double R) {
  check_natural_inputs(fn, omega, a, b, q, R);
  NaturalParts s;
  s.w2 = omega * omega;
  const double aw2 = a * s.w2;
  s.c = b * b / R;
  const double qc = q * s.c;
  s.d = std::hypot(aw2, std::sqrt(qc));             // Eq. (42a)
  s.e = aw2 >= 0.0 ? aw2 + s.d : qc / (s.d - aw2);  // Eq. (41a): e = c k3 = a w^2 + d
  // Eq. (41b) in x = c k6, times -4/c (see the derivation at the top of this file).
  const std::vector<double> coef = {4.0 * (2.0 * a * s.e - s.c), -8.0 * s.e, 4.0 * (a * a + s.w2),
                                    -4.0 * a, 1.0};
  bool found = false;
  for (double x : real_roots_monic(coef)) {
    // Eq. (45) with b g3 = x, b g2 = x^2/2 - a x (Eq. 41c), b g1 - a w^2 = d.
    const double p2 = x - a;
    const double p1 = 0.5 * x * x - a * x + s.w2;
    const bool hurwitz = p2 > 0.0 && p1 > 0.0 && p2 * p1 > s.d;
    if (hurwitz && (!found || x > s.x)) {
      s.x = x;
      found = true;
    }
  }
  if (!found) {
    throw std::runtime_error(std::string(fn) +
                             ": no real root of Eq. 41b gives a stable "
                             "closed loop (Eq. 45) for omega = " +
                             num(omega) + ", a = " + num(a) + ", b = " + num(b) +
                             ", q = " + num(q) + ", R = " + num(R));
  }
  return s;
}

// ---- Riccati solver helpers -----------------------------------------------------------

double sum_abs_offdiag_col(const Eigen::MatrixXd& A, Eigen::Index i) {
  double s = 0.0;
  for (Eigen::Index j = 0; j < A.rows(); ++j)
    if (j != i) s += std::fabs(A(j, i));
  return s;
}
double sum_abs_offdiag_row(const Eigen::MatrixXd& A, Eigen::Index i) {
  double s = 0.0;
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    if (j != i) s += std::fabs(A(i, j));
  return s;
}

// Diagonal power-of-two scaling z = D zhat that balances the Hamiltonian
// [[A, -G], [-Q, -A^T]] while keeping it Hamiltonian: Ahat = D^-1 A D, Ghat = D^-1 G D^-1,
// Qhat = D Q D. Scaling d_i by f multiplies column i of A and row i of Q by f and row i of A
// and of G by 1/f; f is chosen to equalize the two sums (Parlett-Reinsch style). Exact in
// floating point.
Eigen::VectorXd balance_hamiltonian(Eigen::MatrixXd& A, Eigen::MatrixXd& G, Eigen::MatrixXd& Q) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  for (int sweep = 0; sweep < 100; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = sum_abs_offdiag_col(A, i) + Q.row(i).cwiseAbs().sum();
      const double r = sum_abs_offdiag_row(A, i) + G.row(i).cwiseAbs().sum();
      if (c == 0.0 || r == 0.0) continue;
      const int ex = static_cast<int>(std::lround(0.5 * std::log2(r / c)));
      if (ex == 0) continue;
      const double f = std::ldexp(1.0, ex);
      if (!(c * f + r / f < 0.95 * (c + r))) continue;
      A.row(i) /= f;
      A.col(i) *= f;
      G.row(i) /= f;
      G.col(i) /= f;
      Q.row(i) *= f;
      Q.col(i) *= f;
      d(i) *= f;
      changed = true;
    }
    if (!changed) break;
  }
  return d;
}

Eigen::MatrixXd care_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& K) {
  return A.transpose() * K + K * A - K * G * K + Q;
}

// Solves Ac^T X + X Ac = -Rhs by the Kronecker form (I (x) Ac^T + Ac^T (x) I) vec X.
Eigen::MatrixXd lyapunov(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& Rhs) {
  const Eigen::Index n = Ac.rows();
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n * n, n * n);
  const Eigen::MatrixXd At = Ac.transpose();
  for (Eigen::Index j = 0; j < n; ++j) {
    L.block(j * n, j * n, n, n) += At;  // I (x) Ac^T
    for (Eigen::Index i = 0; i < n; ++i) {
      L.block(i * n, j * n, n, n).diagonal().array() += At(i, j);  // Ac^T (x) I
    }
  }
  const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(Rhs.data(), n * n);
  const Eigen::VectorXd v = L.fullPivLu().solve(rhs);
  Eigen::MatrixXd X = Eigen::Map<const Eigen::MatrixXd>(v.data(), n, n);
  return 0.5 * (X + X.transpose());
}

bool hurwitz_matrix(const Eigen::MatrixXd& Ac) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(Ac, false);
  return (es.eigenvalues().real().array() < 0.0).all();
}

// K = U2 U1^-1 for the stable invariant subspace [U1; U2] of H, or an empty matrix if U1 is
// singular.
Eigen::MatrixXd riccati_from_subspace(const Eigen::MatrixXcd& U1, const Eigen::MatrixXcd& U2) {
  const Eigen::Index n = U1.rows();
  Eigen::FullPivLU<Eigen::MatrixXcd> lu(U1.transpose());
  if (lu.rank() < n) return Eigen::MatrixXd();
  const Eigen::MatrixXcd Xt = lu.solve(U2.transpose());
  const Eigen::MatrixXd K = Xt.transpose().real();
  return 0.5 * (K + K.transpose());
}

double relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                         const Eigen::MatrixXd& Q, const Eigen::MatrixXd& K) {
  const Eigen::MatrixXd AtK = A.transpose() * K;
  const Eigen::MatrixXd KGK = K * G * K;
  const double scale = 2.0 * AtK.norm() + KGK.norm() + Q.norm();
  const double res = (AtK + AtK.transpose() - KGK + Q).norm();
  return scale > 0.0 ? res / scale : res;
}

}  // namespace

// ---- modal model ------------------------------------------------------------------------

double modal_command(const ModalGains& g, double u, double u_dot, double u_ddot) {
  return -(g.g1 * u + g.g2 * u_dot + g.g3 * u_ddot);  // Eq. (43)
}

Eigen::Matrix3d modal_state_matrix(double omega, double a) {
  require_nonnegative("modal_state_matrix", "omega", omega);
  require_finite("modal_state_matrix", "a", a);
  const double w2 = omega * omega;
  Eigen::Matrix3d A;
  A << 0.0, 1.0, 0.0,  // Eq. (33c)
      0.0, 0.0, 1.0,   //
      a * w2, -w2, a;  // Eq. (31): u''' = a w^2 u - w^2 u' + a u'' + b f_c
  return A;
}

Eigen::Vector3d modal_input_vector(double b) {
  require_nonzero("modal_input_vector", "b", b);
  return Eigen::Vector3d(0.0, 0.0, b);  // Eq. (33b)
}

Eigen::Matrix3d natural_weight_matrix(double q) {
  require_nonnegative("natural_weight_matrix", "q", q);
  return Eigen::Vector3d(q, 1.0, 0.0).asDiagonal();  // Eq. (36)
}

Eigen::Vector3d closed_loop_coefficients(double omega, double a, double b, const ModalGains& g) {
  const char* fn = "closed_loop_coefficients";
  require_nonnegative(fn, "omega", omega);
  require_finite(fn, "a", a);
  require_finite(fn, "b", b);
  require_finite(fn, "g.g1", g.g1);
  require_finite(fn, "g.g2", g.g2);
  require_finite(fn, "g.g3", g.g3);
  const double w2 = omega * omega;
  return Eigen::Vector3d(b * g.g3 - a,        // Eq. (45)
                         b * g.g2 + w2,       //
                         b * g.g1 - a * w2);  //
}

Eigen::Vector3cd closed_loop_poles(double omega, double a, double b, const ModalGains& g) {
  const Eigen::Vector3d p = closed_loop_coefficients(omega, a, b, g);
  Eigen::Matrix3d C;
  C << -p(0), -p(1), -p(2), 1.0, 0.0, 0.0, 0.0, 1.0, 0.0;
  Eigen::EigenSolver<Eigen::Matrix3d> es(C, false);
  Eigen::Vector3cd s = es.eigenvalues();
  using cd = std::complex<double>;
  auto poly = [&](cd z, cd& dz) {
    dz = (3.0 * z + 2.0 * p(0)) * z + p(1);
    return ((z + p(0)) * z + p(1)) * z + p(2);
  };
  for (int i = 0; i < 3; ++i) {
    cd dz;
    cd f = poly(s(i), dz);
    for (int it = 0; it < 10 && std::abs(f) > 0.0 && std::abs(dz) > 0.0; ++it) {
      const cd zn = s(i) - f / dz;
      cd dzn;
      const cd fn = poly(zn, dzn);
      if (!(std::abs(fn) < std::abs(f))) break;
      s(i) = zn;
      f = fn;
      dz = dzn;
    }
  }
  std::sort(s.data(), s.data() + 3, [](const cd& l, const cd& r) { return l.imag() < r.imag(); });
  return s;
}

bool closed_loop_stable(double omega, double a, double b, const ModalGains& g) {
  const Eigen::Vector3d p = closed_loop_coefficients(omega, a, b, g);
  return p(0) > 0.0 && p(2) > 0.0 && p(0) * p(1) > p(2);  // Routh-Hurwitz on Eq. (45)
}

// ---- natural control ------------------------------------------------------------------

NaturalQuartic natural_quartic(double omega, double a, double b, double q, double R) {
  check_natural_inputs("natural_quartic", omega, a, b, q, R);
  const double w2 = omega * omega, aw2 = a * w2, c = b * b / R;
  NaturalQuartic z;
  z.d = std::hypot(aw2, std::sqrt(q * c));                        // Eq. (42a)
  const double e = aw2 >= 0.0 ? aw2 + z.d : q * c / (z.d - aw2);  // a w^2 + d
  const double k3 = e / c;                                        // Eq. (41a)
  z.C0 = (a * k3 - 0.5) / z.d;                                    // Eq. (42b)
  z.C1 = -e / z.d;                                                // Eq. (42c)
  z.C2 = b * b / (2.0 * z.d * R) * (w2 + a * a);                  // Eq. (42d)
  z.C3 = -std::pow(b, 4) * a / (2.0 * z.d * R * R);               // Eq. (42e)
  z.C4 = std::pow(b, 6) / (8.0 * z.d * R * R * R);                // Eq. (42f)
  return z;
}

Eigen::Matrix3d natural_riccati_closed_form(double omega, double a, double b, double q, double R) {
  const NaturalParts s = natural_parts("natural_riccati_closed_form", omega, a, b, q, R);
  const double aw2 = a * s.w2;
  const double k3 = s.e / s.c;                                // Eq. (41a)
  const double k6 = s.x / s.c;                                // Eq. (41b)
  const double k5 = -a * k6 + 0.5 * s.c * k6 * k6;            // Eq. (41c)
  const double k2 = s.e * k6 - a * k3 - aw2 * k6;             // Eq. (37), entry (1,3)
  const double k1 = s.w2 * k3 - aw2 * k5 + s.e * k5;          // Eq. (37), entry (1,2)
  const double k4 = s.c * k5 * k6 - a * k5 - k3 + s.w2 * k6;  // Eq. (37), entry (2,3)
  Eigen::Matrix3d K;
  K << k1, k2, k3, k2, k4, k5, k3, k5, k6;  // Eq. (38)
  return K;
}

NaturalGains natural_gains_from_riccati(const Eigen::Matrix3d& K, double b, double R) {
  const char* fn = "natural_gains_from_riccati";
  if (!K.allFinite()) bad(fn, "K", "(non-finite entries)", "a finite symmetric 3x3 matrix");
  require_nonzero(fn, "b", b);
  require_positive(fn, "R", R);
  NaturalGains g;
  g.g1 = b * K(2, 0) / R;  // Eq. (44a)
  g.g2 = b * K(2, 1) / R;  // Eq. (44b)
  g.g3 = b * K(2, 2) / R;  // Eq. (44c)
  return g;
}

NaturalGains natural_gains_closed_form(double omega, double a, double b, double q, double R) {
  const NaturalParts s = natural_parts("natural_gains_closed_form", omega, a, b, q, R);
  NaturalGains g;
  g.g1 = s.e / b;                          // Eq. (44a) with Eq. (41a): b k3 / R = e / b
  g.g2 = (0.5 * s.x * s.x - a * s.x) / b;  // Eq. (44b) with Eq. (41c)
  g.g3 = s.x / b;                          // Eq. (44c): b k6 / R = x / b
  return g;
}

NaturalGains natural_gains_riccati(double omega, double a, double b, double q, double R) {
  check_natural_inputs("natural_gains_riccati", omega, a, b, q, R);
  const Eigen::Matrix3d K = care_solve(modal_state_matrix(omega, a), modal_input_vector(b),
                                       natural_weight_matrix(q), R);  // Eq. (37)
  return natural_gains_from_riccati(K, b, R);                         // Eq. (44)
}

ClassicalGains classical_natural_gains(double omega, double q, double R) {
  const char* fn = "classical_natural_gains";
  require_nonnegative(fn, "omega", omega);
  require_positive(fn, "q", q);
  require_positive(fn, "R", R);
  // Riccati of A = [[0,1],[-w^2,0]], B = [0,1], Q = diag(q,1): with P = [[p1,p2],[p2,p3]],
  // entry (1,1): p2^2/R + 2 w^2 p2 - q = 0; entry (2,2): p3^2/R = 1 + 2 p2; g = (p2, p3)/R.
  const double w2 = omega * omega, qR = q / R;
  ClassicalGains g;
  g.g1 = qR / (std::sqrt(w2 * w2 + qR) + w2);  // = sqrt(w^4 + q/R) - w^2, no cancellation
  g.g2 = std::sqrt(1.0 / R + 2.0 * g.g1);
  return g;
}

// ---- Riccati solver ---------------------------------------------------------------------

namespace {

// Shapes, finite entries and a symmetric Q, as care_solve requires them.
void check_care_inputs(const char* fn, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                       const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const Eigen::Index n = A.rows();
  auto shape = [](const Eigen::MatrixXd& X) {
    return std::to_string(X.rows()) + "x" + std::to_string(X.cols());
  };
  if (n == 0 || A.cols() != n) bad(fn, "A", shape(A), "a nonempty square matrix");
  if (B.rows() != n || B.cols() == 0) {
    bad(fn, "B", shape(B), std::to_string(n) + " rows and at least one column");
  }
  const Eigen::Index m = B.cols();
  if (Q.rows() != n || Q.cols() != n) bad(fn, "Q", shape(Q), "the shape of A");
  if (R.rows() != m || R.cols() != m) bad(fn, "R", shape(R), "square with B's column count");
  if (!A.allFinite()) bad(fn, "A", "(non-finite entries)", "finite entries");
  if (!B.allFinite()) bad(fn, "B", "(non-finite entries)", "finite entries");
  if (!Q.allFinite()) bad(fn, "Q", "(non-finite entries)", "finite entries");
  if (!R.allFinite()) bad(fn, "R", "(non-finite entries)", "finite entries");
  if ((Q - Q.transpose()).norm() > 1e-12 * Q.norm()) {
    bad(fn, "Q", "(asymmetric, ||Q - Q^T|| = " + num((Q - Q.transpose()).norm()) + ")",
        "a symmetric matrix");
  }
}

// The stabilizing solution from the eigenvectors of the n stable eigenvalues of the
// Hamiltonian [[A, -G], [-Q, -A^T]].
Eigen::MatrixXd stabilizing_solution(const char* fn, const Eigen::MatrixXd& Ab,
                                     const Eigen::MatrixXd& Gb, const Eigen::MatrixXd& Qb) {
  const Eigen::Index n = Ab.rows();
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << Ab, -Gb, -Qb, -Ab.transpose();

  Eigen::EigenSolver<Eigen::MatrixXd> es(H);
  const double axis_tol = 1e3 * std::numeric_limits<double>::epsilon() * H.norm();
  std::vector<Eigen::Index> stable;
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    const double re = es.eigenvalues()(i).real();
    if (std::fabs(re) <= axis_tol) {
      throw std::invalid_argument(
          std::string(fn) + ": the Hamiltonian has the eigenvalue " + num(re) + " + " +
          num(es.eigenvalues()(i).imag()) +
          " i on the imaginary axis; expected (A, B) stabilizable and (A, Q) detectable");
    }
    if (re < 0.0) stable.push_back(i);
  }
  Eigen::MatrixXd K;
  if (static_cast<Eigen::Index>(stable.size()) == n) {
    Eigen::MatrixXcd U(2 * n, n);
    for (Eigen::Index j = 0; j < n; ++j) U.col(j) = es.eigenvectors().col(stable[j]);
    K = riccati_from_subspace(U.topRows(n), U.bottomRows(n));
  }
  // At a defective (Jordan) eigenvalue the eigenvectors are accurate to ~sqrt(eps) only, yet
  // still independent in floating point; the Newton steps of care_solve restore full accuracy.
  if (K.size() == 0 || !K.allFinite() || !hurwitz_matrix(Ab - Gb * K)) {
    // The stable invariant subspace has no graph form [I; K] (e.g. an uncontrollable
    // unstable mode, whose Hamiltonian eigenvalues stay off the imaginary axis).
    throw std::invalid_argument(std::string(fn) +
                                ": no stabilizing solution (the stable invariant subspace of "
                                "the Hamiltonian is not of the form [I; K]); expected (A, B) "
                                "stabilizable and (A, Q) detectable");
  }
  return K;
}

// Newton (Kleinman) defect correction: (A - G K)^T dK + dK (A - G K) = -Res(K).
void newton_refine(const Eigen::MatrixXd& Ab, const Eigen::MatrixXd& Gb, const Eigen::MatrixXd& Qb,
                   Eigen::MatrixXd& K) {
  double res = relative_residual(Ab, Gb, Qb, K);
  for (int it = 0; it < 20 && res > 0.0; ++it) {
    const Eigen::MatrixXd Kn = K + lyapunov(Ab - Gb * K, care_residual(Ab, Gb, Qb, K));
    const double resn = relative_residual(Ab, Gb, Qb, Kn);
    if (!(resn < res)) break;  // the rounding floor is reached
    const bool slow = resn > 0.5 * res;
    K = Kn;
    res = resn;
    if (slow && res < 1e-14) break;
  }
}

}  // namespace

Eigen::MatrixXd care_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const char* fn = "care_solve";
  check_care_inputs(fn, A, B, Q, R);
  const Eigen::Index m = B.cols();
  Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (R + R.transpose()));
  if ((R - R.transpose()).norm() > 1e-12 * R.norm() || llt.info() != Eigen::Success) {
    bad(fn, "R", m == 1 ? num(R(0, 0)) : "(not symmetric positive definite)",
        "a symmetric positive definite weight");
  }
  Eigen::MatrixXd Ab = A;
  Eigen::MatrixXd Gb = B * llt.solve(B.transpose());  // B R^-1 B^T
  Gb = 0.5 * (Gb + Gb.transpose());
  Eigen::MatrixXd Qb = 0.5 * (Q + Q.transpose());
  const Eigen::VectorXd d = balance_hamiltonian(Ab, Gb, Qb);

  Eigen::MatrixXd K = stabilizing_solution(fn, Ab, Gb, Qb);
  newton_refine(Ab, Gb, Qb, K);
  // Back to the original coordinates: K = D^-1 Khat D^-1.
  const Eigen::VectorXd dinv = d.cwiseInverse();
  K = dinv.asDiagonal() * K * dinv.asDiagonal();
  return 0.5 * (K + K.transpose());
}

Eigen::Matrix3d care_solve(const Eigen::Matrix3d& A, const Eigen::Vector3d& B,
                           const Eigen::Matrix3d& Q, double R) {
  if (!std::isfinite(R) || !(R > 0.0)) bad("care_solve", "R", num(R), "a finite number > 0");
  const Eigen::MatrixXd K = care_solve(Eigen::MatrixXd(A), Eigen::MatrixXd(B), Eigen::MatrixXd(Q),
                                       Eigen::MatrixXd::Constant(1, 1, R));
  return K;
}

double care_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                              const Eigen::MatrixXd& K) {
  const char* fn = "care_relative_residual";
  const Eigen::Index n = A.rows();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || K.rows() != n ||
      K.cols() != n || R.rows() != B.cols() || R.cols() != B.cols()) {
    bad(fn, "shapes", "(inconsistent)", "A, Q, K n x n, B n x m, R m x m");
  }
  const Eigen::MatrixXd G = B * R.llt().solve(B.transpose());
  return relative_residual(A, G, Q, K);
}

// ---- pole allocation --------------------------------------------------------------------

PoleGains pole_allocation_gains(double omega, double a, double b, double alpha, double beta,
                                double gamma) {
  const char* fn = "pole_allocation_gains";
  require_nonnegative(fn, "omega", omega);
  require_finite(fn, "a", a);
  require_nonzero(fn, "b", b);
  require_negative(fn, "alpha", alpha, "the poles alpha +- i beta must decay");
  require_finite(fn, "beta", beta);
  require_negative(fn, "gamma", gamma, "the pole gamma must decay");
  const double w2 = omega * omega, rho2 = alpha * alpha + beta * beta;
  // Eq. (47) = Eq. (45) coefficient by coefficient.
  PoleGains g;
  g.g1 = (a * w2 - gamma * rho2) / b;            // Eq. (48a)
  g.g2 = (2.0 * gamma * alpha + rho2 - w2) / b;  // Eq. (48b)
  g.g3 = (a - 2.0 * alpha - gamma) / b;          // Eq. (48c)
  return g;
}

// ---- uniform damping control ------------------------------------------------------------

UdcGains udc_gains(double alpha, double a, double b, double gamma, double omega) {
  const char* fn = "udc_gains";
  require_negative(fn, "alpha", alpha, "uniform decay rate of the modes");
  require_finite(fn, "a", a);
  require_nonzero(fn, "b", b);
  require_negative(fn, "gamma", gamma, "the third pole must decay");
  require_nonnegative(fn, "omega", omega);
  const double w2 = omega * omega;
  // Eq. (48) with alpha_r = alpha, beta_r = omega_r, gamma_r = gamma.
  UdcGains g;
  g.g1 = ((a - gamma) * w2 - gamma * alpha * alpha) / b;  // Eq. (61a)
  g.g2 = (2.0 * gamma * alpha + alpha * alpha) / b;       // Eq. (61b)
  g.g3 = (a - 2.0 * alpha - gamma) / b;                   // Eq. (61c)
  return g;
}

UdcGains udc_uniform_gains(double alpha, double a, double b) {
  const char* fn = "udc_uniform_gains";
  require_negative(fn, "alpha", alpha, "uniform decay rate of the modes");
  require_negative(fn, "a", a, "gamma = a must be a decaying actuator pole");
  require_nonzero(fn, "b", b);
  // Eq. (61) with gamma = a: the omega^2 term of g1 vanishes.
  UdcGains g;
  g.g1 = -a * alpha * alpha / b;                 // Eq. (62a) (printed without the factor a)
  g.g2 = (2.0 * a * alpha + alpha * alpha) / b;  // Eq. (62b)
  g.g3 = -2.0 * alpha / b;                       // Eq. (62c)
  return g;
}

double udc_equivalent_R(double a, double b, double alpha) {
  const char* fn = "udc_equivalent_R";
  require_nonzero(fn, "a", a);
  require_nonzero(fn, "b", b);
  require_negative(fn, "alpha", alpha, "uniform decay rate of the modes");
  return b * b / (2.0 * a * a * alpha * alpha);  // Eq. (63)
}

Eigen::VectorXd udc_centralized(const Eigen::MatrixXd& M, const Eigen::VectorXd& x,
                                const Eigen::VectorXd& x_dot, const Eigen::VectorXd& x_ddot,
                                const UdcGains& g) {
  const char* fn = "udc_centralized";
  const Eigen::Index n = M.rows();
  if (M.cols() != n || n == 0) {
    bad(fn, "M", std::to_string(M.rows()) + "x" + std::to_string(M.cols()),
        "a nonempty square mass matrix");
  }
  auto check_vec = [&](const char* name, const Eigen::VectorXd& v) {
    if (v.size() != n) {
      bad(fn, std::string(name) + ".size()", std::to_string(v.size()),
          std::to_string(n) + " (the order of M)");
    }
    if (!v.allFinite()) bad(fn, name, "(non-finite entries)", "finite entries");
  };
  if (!M.allFinite()) bad(fn, "M", "(non-finite entries)", "finite entries");
  check_vec("x", x);
  check_vec("x_dot", x_dot);
  check_vec("x_ddot", x_ddot);
  require_finite(fn, "g.g1", g.g1);
  require_finite(fn, "g.g2", g.g2);
  require_finite(fn, "g.g3", g.g3);
  return -(M * (x * g.g1 + x_dot * g.g2 + x_ddot * g.g3));  // Eq. (60)
}

double udc_decentralized(double m_il, double x, double x_dot, double x_ddot, const UdcGains& g) {
  const char* fn = "udc_decentralized";
  require_positive(fn, "m_il", m_il);
  require_finite(fn, "x", x);
  require_finite(fn, "x_dot", x_dot);
  require_finite(fn, "x_ddot", x_ddot);
  require_finite(fn, "g.g1", g.g1);
  require_finite(fn, "g.g2", g.g2);
  require_finite(fn, "g.g3", g.g3);
  return -m_il * (x * g.g1 + x_dot * g.g2 + x_ddot * g.g3);  // Eq. (64)
}

}  // namespace scole
