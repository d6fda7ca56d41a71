// Modal vibration control laws of Sec. VI (Meirovitch & Quinn): natural control with and
// without actuator dynamics (Eq. 32-45), pole allocation (Eq. 46-48) and uniform damping
// control, centralized and decentralized (Eq. 56-64). Pure math: no DDS, no state.
//
// Inputs and outputs:
//   in   per mode r: omega (rad/s, >= 0; 0 = rigid-body mode), the actuator constants a (1/s)
//        and b (1/s, command to force gain rate) of Eq. 27  F_dot = a F + b F_c, the weights
//        q (Eq. 36, 1/s^2 times the modal units) and R (Eq. 35), or the desired poles
//        alpha +- i beta, gamma (1/s) of Eq. 46.
//   out  gains g1 (1/s^2), g2 (1/s), g3 (1) of the modal command force
//        f_c = -(g1 u + g2 u_dot + g3 u_ddot)  (Eq. 43) when F_c and F share a unit (b then in
//        1/s); u is the mass-normalized modal coordinate of Eq. 24 (slug^1/2 ft for
//        translations), f_c and f the modal forces of Eq. 29 (lbf / slug^1/2).
//   in   udc_centralized / udc_decentralized: mass matrix M (slug, slug ft^2), nodal
//        displacements x (ft, rad), velocities x_dot, accelerations x_ddot
//   out  command forces F_c (lbf, ft-lbf), Eq. 60 / Eq. 64.
//
// The modal model with actuator dynamics (Eq. 30-33; the transcription lost the third dot of
// u_r''' in Eq. 30-31): u''' + w^2 u' = f', f' = a f + b f_c, f = u'' + w^2 u, hence
//   z = [u, u', u''],  z' = A z + b~ f_c,  A = [[0,1,0],[0,0,1],[a w^2, -w^2, a]],
//   b~ = [0, 0, b]  (Eq. 32-33).
// Its closed loop under Eq. 43 has the characteristic polynomial (Eq. 45)
//   s^3 + (b g3 - a) s^2 + (b g2 + w^2) s + (b g1 - a w^2).
//
// Bad input throws std::invalid_argument naming the function, the parameter, its value and
// what was expected.
#pragma once

#include <Eigen/Dense>

namespace scole {

// Gains of the modal command force f_c = -(g1 u + g2 u_dot + g3 u_ddot) (Eq. 43). One type
// for the three laws: natural control (Eq. 44), pole allocation (Eq. 48), UDC (Eq. 61-62).
struct ModalGains {
  double g1 = 0.0;
  double g2 = 0.0;
  double g3 = 0.0;
};
using NaturalGains = ModalGains;
using PoleGains = ModalGains;
using UdcGains = ModalGains;

// Classical natural control (no actuator dynamics): f = -(g1 u + g2 u_dot).
struct ClassicalGains {
  double g1 = 0.0;
  double g2 = 0.0;
};

// f_c = -(g1 u + g2 u_dot + g3 u_ddot)  (Eq. 43, Eq. 58 per mode).
double modal_command(const ModalGains& g, double u, double u_dot, double u_ddot);

// A_r of Eq. 33c and b~ of Eq. 33b. omega >= 0, a and b finite.
Eigen::Matrix3d modal_state_matrix(double omega, double a);
Eigen::Vector3d modal_input_vector(double b);
// Q_r of Eq. 36: diag(q, 1, 0). q finite >= 0.
Eigen::Matrix3d natural_weight_matrix(double q);

// Coefficients (p2, p1, p0) of the monic closed-loop polynomial of Eq. 45,
// s^3 + p2 s^2 + p1 s + p0.
Eigen::Vector3d closed_loop_coefficients(double omega, double a, double b, const ModalGains& g);
// The three roots of Eq. 45 (companion-matrix eigenvalues, Newton-polished), sorted by
// imaginary part (the real root of a complex pair is in the middle).
Eigen::Vector3cd closed_loop_poles(double omega, double a, double b, const ModalGains& g);
// Routh-Hurwitz on Eq. 45: p2 > 0, p0 > 0 and p2 p1 > p0 (all poles in the open LHP).
bool closed_loop_stable(double omega, double a, double b, const ModalGains& g);

// ---------------------------------------------------------------------------------------
// Natural control with actuator dynamics (Eq. 34-44).
//
// Parameters for every natural-control function: omega >= 0 (rad/s), a finite (1/s), b != 0,
// q > 0 (Eq. 36: q = omega^2 for elastic modes, user-chosen for rigid ones; q = 0 is refused
// because at omega = 0 it leaves (A, Q^1/2) undetectable and Eq. 42 divides by d = 0),
// R > 0 (Eq. 35).

// The printed quartic of Eq. 41b-42 in k6 = K_33: sum_i C_i k6^i = 0, and d of Eq. 42a.
// Re-derived from Eq. 37 (see control_laws.cpp): the printed coefficients are right.
struct NaturalQuartic {
  double d = 0.0;
  double C0 = 0.0, C1 = 0.0, C2 = 0.0, C3 = 0.0, C4 = 0.0;
};
NaturalQuartic natural_quartic(double omega, double a, double b, double q, double R);

// The stabilizing solution K_r of the Riccati equation Eq. 37 in the closed form of
// Eq. 38 and 41: k3 from 41a, k6 the root of 41b that makes Eq. 45 Hurwitz, k5 from 41c,
// k1, k2, k4 from the remaining entries of Eq. 37.
Eigen::Matrix3d natural_riccati_closed_form(double omega, double a, double b, double q, double R);
// Eq. 39-40, 44: g = (b / R) (k3, k5, k6) of a symmetric K; b != 0, R > 0.
NaturalGains natural_gains_from_riccati(const Eigen::Matrix3d& K, double b, double R);
// Eq. 41-44 in closed form.
NaturalGains natural_gains_closed_form(double omega, double a, double b, double q, double R);
// Eq. 37 solved numerically by care_solve, then Eq. 44.
NaturalGains natural_gains_riccati(double omega, double a, double b, double q, double R);

// Classical natural control that ignores the actuator (the '+' points of Fig. 4): the modal
// model u'' + w^2 u = f with the index int (q u^2 + u'^2 + R f^2) dt and f = -(g1 u + g2 u'):
//   g1 = sqrt(w^4 + q/R) - w^2,  g2 = sqrt(1/R + 2 g1).
// omega >= 0, q > 0, R > 0.
ClassicalGains classical_natural_gains(double omega, double q, double R);

// ---------------------------------------------------------------------------------------
// Continuous algebraic Riccati equation  A^T K + K A - K B R^-1 B^T K + Q = 0 (Eq. 37 with
// its sign flipped). Returns the symmetric stabilizing solution (A - B R^-1 B^T K Hurwitz).
// Method: diagonal power-of-two balancing of the Hamiltonian, its stable invariant subspace
// from a complex eigen-decomposition, then Newton (Kleinman) defect-correction steps.
// Intended for small n (the Lyapunov steps use the n^2 x n^2 Kronecker system).
// Throws std::invalid_argument on bad shapes, non-finite entries, Q not symmetric, R not
// symmetric positive definite, or when no stabilizing solution exists (Hamiltonian
// eigenvalues on the imaginary axis: (A, B) not stabilizable or (A, Q) not detectable).
Eigen::Matrix3d care_solve(const Eigen::Matrix3d& A, const Eigen::Vector3d& B,
                           const Eigen::Matrix3d& Q, double R);
Eigen::MatrixXd care_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);
// ||A^T K + K A - K B R^-1 B^T K + Q||_F divided by the sum of the Frobenius norms of its
// four terms: the backward error of K, ~1e-16 for a solution exact to rounding.
double care_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                              const Eigen::MatrixXd& K);

// ---------------------------------------------------------------------------------------
// Pole allocation (Eq. 46-48): closed-loop poles alpha +- i beta and gamma. omega >= 0, a
// finite, b != 0, alpha < 0 and gamma < 0 (decaying), beta finite (the closed-loop
// frequency; its sign does not matter).
PoleGains pole_allocation_gains(double omega, double a, double b, double alpha, double beta,
                                double gamma);

// ---------------------------------------------------------------------------------------
// Uniform damping control (Eq. 60-64).
// Eq. 61: the gains of mode r for the poles alpha +- i omega_r, gamma (pole allocation with
// beta_r = omega_r). alpha < 0, gamma < 0, a finite, b != 0, omega >= 0.
UdcGains udc_gains(double alpha, double a, double b, double gamma, double omega);
// Eq. 62 (gamma = a): g1 = -a alpha^2 / b, g2 = (2 a alpha + alpha^2) / b, g3 = -2 alpha / b,
// the same for every mode. alpha < 0, a < 0, b != 0.
UdcGains udc_uniform_gains(double alpha, double a, double b);
// Eq. 63: the natural-control weight R = b^2 / (2 a^2 alpha^2) whose gains UDC approximates.
// alpha < 0, a != 0 finite, b != 0.
double udc_equivalent_R(double a, double b, double alpha);
// Eq. 60: F_c = -M (x g1 + x_dot g2 + x_ddot g3). Equivalent to the modal law Eq. 58 only
// when the gains are the same for all modes, i.e. the Eq. 62 gains. M square N x N, the
// vectors of length N, all finite.
Eigen::VectorXd udc_centralized(const Eigen::MatrixXd& M, const Eigen::VectorXd& x,
                                const Eigen::VectorXd& x_dot, const Eigen::VectorXd& x_ddot,
                                const UdcGains& g);
// Eq. 64: the collocated, decentralized force at node i, direction l:
// F_c,il = -m_il (x_il g1 + x_dot_il g2 + x_ddot_il g3), m_il the diagonal mass entry (> 0).
double udc_decentralized(double m_il, double x, double x_dot, double x_ddot, const UdcGains& g);

}  // namespace scole
