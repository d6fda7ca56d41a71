// Tests of the modal control laws of Sec. VI: natural control with and without actuator
// dynamics (Eq. 32-45), the Riccati solver, pole allocation (Eq. 46-48) and uniform damping
// control (Eq. 60-64).
#include "controllers/control_laws.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace scole {
namespace {

const double kPi = 3.14159265358979323846;
const double kEps = 2.220446049250313e-16;

void expect_invalid(const std::function<void()>& fn, std::initializer_list<std::string> pieces) {
  try {
    fn();
    ADD_FAILURE() << "no exception thrown";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const auto& p : pieces) {
      EXPECT_NE(msg.find(p), std::string::npos)
          << "message \"" << msg << "\" lacks \"" << p << "\"";
    }
  }
}

double rel(double x, double ref) { return std::fabs(x - ref) / std::fabs(ref); }

// A realistic modal spectrum: the rigid-body modes (omega = 0) and elastic modes from 0.3 Hz
// to 80 Hz (SCOLE's first elastic modes are a fraction of a Hz; 15 modeled modes stay far
// below 80 Hz), the Fig. 4 actuator sweep of a, the paper's weights R, b = 1.
const std::vector<double> kOmegas = {0.0,          2 * kPi * 0.3, 2 * kPi * 1.0, 2 * kPi * 3.0,
                                     2 * kPi * 10, 2 * kPi * 30,  2 * kPi * 80};
const std::vector<double> kAs = {-1.0, -5.0, -10.0, -50.0};
const std::vector<double> kRs = {0.01, 0.1, 0.5};

// Eq. 36: q = omega^2 for elastic modes; the rigid modes take q = 1.
double eq36_q(double omega) { return omega == 0.0 ? 1.0 : omega * omega; }

std::string where(double w, double a, double q, double R) {
  return "omega=" + std::to_string(w) + " a=" + std::to_string(a) + " q=" + std::to_string(q) +
         " R=" + std::to_string(R);
}

Eigen::MatrixXd X1(double v) { return Eigen::MatrixXd::Constant(1, 1, v); }

// ---------------------------------------------------------------------------------------
// Natural control with actuator dynamics.

TEST(NaturalControl, ModalModelMatchesEq33AndEq45) {
  // Eq. 33c last row [a w^2, -w^2, a] (Eq. 31 with the third dot restored), b~ = [0,0,b].
  const double w = 3.0, a = -10.0, b = 2.0;
  const Eigen::Matrix3d A = modal_state_matrix(w, a);
  EXPECT_EQ(A(2, 0), a * w * w);
  EXPECT_EQ(A(2, 1), -w * w);
  EXPECT_EQ(A(2, 2), a);
  EXPECT_EQ(A(0, 1), 1.0);
  EXPECT_EQ(A(1, 2), 1.0);
  EXPECT_EQ(modal_input_vector(b), Eigen::Vector3d(0, 0, b));
  // Eq. 45 is det(sI - (A - b~ g^T)): compare with the characteristic polynomial of the
  // closed-loop matrix from its eigenvalues (entries O(100): 1e-10 absolute is ~1e3 ulp).
  const ModalGains g{1.5, 0.7, 0.3};
  const Eigen::Matrix3d Acl = A - modal_input_vector(b) * Eigen::RowVector3d(g.g1, g.g2, g.g3);
  const Eigen::Vector3cd s = Eigen::EigenSolver<Eigen::Matrix3d>(Acl, false).eigenvalues();
  const std::complex<double> p2 = -(s(0) + s(1) + s(2));
  const std::complex<double> p1 = s(0) * s(1) + s(0) * s(2) + s(1) * s(2);
  const std::complex<double> p0 = -s(0) * s(1) * s(2);
  const Eigen::Vector3d p = closed_loop_coefficients(w, a, b, g);
  EXPECT_NEAR(p(0), p2.real(), 1e-10);
  EXPECT_NEAR(p(1), p1.real(), 1e-10);
  EXPECT_NEAR(p(2), p0.real(), 1e-10);
  EXPECT_DOUBLE_EQ(modal_command(g, 1.0, 2.0, 3.0), -(1.5 + 1.4 + 0.9));  // Eq. 43
}

// The closed form (Eq. 41-44) equals the numerical Riccati solution (Eq. 37) for every mode
// of the spectrum, rigid (omega = 0, q = 1) and elastic (q = omega^2, Eq. 36). Tolerance
// 1e-8 relative, as required; both agree to ~3e-12 here: the closed form is accurate to a
// few ulp, the Riccati solver to its backward error times the conditioning of the gains.
TEST(NaturalControl, ClosedFormEqualsRiccatiOverSpectrum) {
  int cases = 0;
  for (double w : kOmegas)
    for (double a : kAs)
      for (double R : kRs) {
        const double q = eq36_q(w);
        const NaturalGains c = natural_gains_closed_form(w, a, 1.0, q, R);
        const NaturalGains r = natural_gains_riccati(w, a, 1.0, q, R);
        EXPECT_LT(rel(c.g1, r.g1), 1e-8) << where(w, a, q, R);
        EXPECT_LT(rel(c.g2, r.g2), 1e-8) << where(w, a, q, R);
        EXPECT_LT(rel(c.g3, r.g3), 1e-8) << where(w, a, q, R);
        // The whole K of Eq. 38, entry by entry (k1, k2, k4 from Eq. 37's other entries).
        const Eigen::Matrix3d Kc = natural_riccati_closed_form(w, a, 1.0, q, R);
        const Eigen::Matrix3d Kr = care_solve(modal_state_matrix(w, a), modal_input_vector(1.0),
                                              natural_weight_matrix(q), R);
        for (int i = 0; i < 9; ++i) {
          EXPECT_LT(rel(Kc(i), Kr(i)), 1e-8) << where(w, a, q, R) << " entry " << i;
        }
        ++cases;
      }
  EXPECT_EQ(cases, 7 * 4 * 3);
}

// Sec. VII takes q = 1 for all modes. For a < 0 and a^2 w^4 >> q b^2/R, k3 = (R/b^2)(a w^2 +
// d) of Eq. 41a is a difference of two nearly equal numbers; the closed form evaluates it as
// q / (d - a w^2) instead. The naive formula keeps only ~2 of 16 digits at 80 Hz, a = -50
// (shown below), while the implemented path still meets 1e-8 against the Riccati solution.
TEST(NaturalControl, SmallWeightHighModesAvoidCancellation) {
  for (double w : kOmegas)
    for (double a : kAs)
      for (double R : kRs) {
        const NaturalGains c = natural_gains_closed_form(w, a, 1.0, 1.0, R);
        const NaturalGains r = natural_gains_riccati(w, a, 1.0, 1.0, R);
        EXPECT_LT(rel(c.g1, r.g1), 1e-8) << where(w, a, 1.0, R);
        EXPECT_LT(rel(c.g2, r.g2), 1e-8) << where(w, a, 1.0, R);
        EXPECT_LT(rel(c.g3, r.g3), 1e-8) << where(w, a, 1.0, R);
      }
  const double w = 2 * kPi * 80, a = -50.0, R = 0.5, b = 1.0;
  const double aw2 = a * w * w;
  const double naive_g1 = (aw2 + std::sqrt(aw2 * aw2 + b * b / R)) / b;  // Eq. 41a, 44a
  const NaturalGains c = natural_gains_closed_form(w, a, b, 1.0, R);
  EXPECT_GT(rel(naive_g1, c.g1), 1e-8);  // the naive path would fail the 1e-8 requirement
}

// Eq. 42 as printed: the quartic vanishes at the k6 of the numerical Riccati solution. The
// residual is measured against the sum of the magnitudes of its terms; k6 is accurate to
// ~1e-12 and the terms of the quartic amplify that by at most 4 (the degree), so 1e-9 is
// loose, while a wrong coefficient (sign, factor a, power of b or R) leaves an O(1) residual:
// the flipped-sign C3 is checked to fail.
TEST(NaturalControl, PrintedQuarticCoefficientsAreRight) {
  for (double w : kOmegas)
    for (double a : kAs)
      for (double R : kRs) {
        const double q = eq36_q(w);
        const Eigen::Matrix3d K = care_solve(modal_state_matrix(w, a), modal_input_vector(1.0),
                                             natural_weight_matrix(q), R);
        const double k6 = K(2, 2);
        const NaturalQuartic z = natural_quartic(w, a, 1.0, q, R);
        const double t[5] = {z.C0, z.C1 * k6, z.C2 * k6 * k6, z.C3 * k6 * k6 * k6,
                             z.C4 * k6 * k6 * k6 * k6};
        const double sum = t[0] + t[1] + t[2] + t[3] + t[4];
        double mag = 0.0;
        for (double v : t) mag += std::fabs(v);
        EXPECT_LT(std::fabs(sum) / mag, 1e-9) << where(w, a, q, R);
        // k3 of Eq. 41a (R/b^2)(a w^2 + d) = q / (d - a w^2) (the same number without
        // cancellation, a < 0) and k5 of Eq. 41c, against the same solution.
        EXPECT_LT(rel(q / (z.d - a * w * w), K(2, 0)), 1e-8) << where(w, a, q, R);
        EXPECT_LT(rel(-a * k6 + k6 * k6 / (2 * R), K(2, 1)), 1e-8) << where(w, a, q, R);
        if (w == 2 * kPi * 1.0 && a == -10.0 && R == 0.1) {
          const double flipped = sum - 2.0 * t[3];
          EXPECT_GT(std::fabs(flipped) / mag, 1e-3);
        }
      }
}

// The quartic has real roots that do not stabilize: the choice by Eq. 45 matters. The
// stabilizing one is also the largest real root (maximal Riccati solution).
TEST(NaturalControl, StabilizingRootIsTheOnlyHurwitzRealRoot) {
  const double w = 2 * kPi * 1.0, a = -10.0, b = 1.0, R = 0.1, q = w * w;
  const NaturalQuartic z = natural_quartic(w, a, b, q, R);
  Eigen::Matrix4d C = Eigen::Matrix4d::Zero();  // companion of the monic Eq. 41b
  C(0, 0) = -z.C3 / z.C4;
  C(0, 1) = -z.C2 / z.C4;
  C(0, 2) = -z.C1 / z.C4;
  C(0, 3) = -z.C0 / z.C4;
  C(1, 0) = C(2, 1) = C(3, 2) = 1.0;
  const Eigen::Vector4cd roots = Eigen::EigenSolver<Eigen::Matrix4d>(C, false).eigenvalues();
  const NaturalGains chosen = natural_gains_closed_form(w, a, b, q, R);
  int real = 0, stable = 0;
  double largest = -1e300;
  for (int i = 0; i < 4; ++i) {
    if (std::fabs(roots(i).imag()) > 1e-9 * std::abs(roots(i))) continue;
    const double k6 = roots(i).real();
    ++real;
    largest = std::max(largest, k6);
    const double k3 = R / (b * b) * (a * w * w + z.d);         // Eq. 41a
    const double k5 = -a * k6 + b * b / (2 * R) * k6 * k6;     // Eq. 41c
    const NaturalGains g{b * k3 / R, b * k5 / R, b * k6 / R};  // Eq. 44
    if (closed_loop_stable(w, a, b, g)) {
      ++stable;
      EXPECT_LT(rel(g.g3, chosen.g3), 1e-9);  // companion eigenvalue, unpolished: ~1e-12
    }
  }
  EXPECT_GE(real, 2);
  EXPECT_EQ(stable, 1);
  EXPECT_LT(rel(b * largest / R, chosen.g3), 1e-9);
}

// The Riccati residual of both solutions is at the rounding level, the closed loop of
// Eq. 45 is stable, and K is positive definite.
TEST(NaturalControl, ResidualZeroClosedLoopStableKPositiveDefinite) {
  for (double w : kOmegas)
    for (double a : kAs)
      for (double R : kRs) {
        const double q = eq36_q(w);
        const Eigen::Matrix3d A = modal_state_matrix(w, a);
        const Eigen::Vector3d B = modal_input_vector(1.0);
        const Eigen::Matrix3d Q = natural_weight_matrix(q);
        const Eigen::Matrix3d Kr = care_solve(A, B, Q, R);
        const Eigen::Matrix3d Kc = natural_riccati_closed_form(w, a, 1.0, q, R);
        // Backward error: a solution exact to rounding sits at ~1e-16 (measured <= 4e-16);
        // 1e-13 allows the rounding of the residual's own terms with margin.
        EXPECT_LT(care_relative_residual(A, B, Q, X1(R), Kr), 1e-13) << where(w, a, q, R);
        EXPECT_LT(care_relative_residual(A, B, Q, X1(R), Kc), 1e-13) << where(w, a, q, R);
        EXPECT_EQ(Eigen::LLT<Eigen::Matrix3d>(Kc).info(), Eigen::Success) << where(w, a, q, R);
        const NaturalGains g = natural_gains_closed_form(w, a, 1.0, q, R);
        EXPECT_TRUE(closed_loop_stable(w, a, 1.0, g)) << where(w, a, q, R);
        for (int i = 0; i < 3; ++i) {
          EXPECT_LT(closed_loop_poles(w, a, 1.0, g)(i).real(), 0.0) << where(w, a, q, R);
        }
      }
}

// Rigid-body mode (omega = 0): Eq. 41a reduces to k3 = (R/b^2) d with d = |b| sqrt(q/R), so
// g1 = sign(b) sqrt(q/R) and Eq. 45's constant term is b g1 = d; the closed form has no
// singularity for q > 0, even small, and agrees with the Riccati solution (1e-8 as above).
// q = 0 is the singular case (d = 0 in Eq. 42, and the rigid mode is then unobservable in
// the index, so no stabilizing solution exists): it is refused.
TEST(NaturalControl, RigidModeSpecialCase) {
  for (double q : {1.0, 1e-4, 1e-10})
    for (double a : kAs)
      for (double R : kRs) {
        const NaturalGains c = natural_gains_closed_form(0.0, a, 1.0, q, R);
        EXPECT_LT(rel(c.g1, std::sqrt(q / R)), 4 * kEps) << where(0, a, q, R);
        const NaturalGains r = natural_gains_riccati(0.0, a, 1.0, q, R);
        EXPECT_LT(rel(c.g1, r.g1), 1e-8) << where(0, a, q, R);
        EXPECT_LT(rel(c.g2, r.g2), 1e-8) << where(0, a, q, R);
        EXPECT_LT(rel(c.g3, r.g3), 1e-8) << where(0, a, q, R);
        EXPECT_TRUE(closed_loop_stable(0.0, a, 1.0, c));
      }
  const NaturalGains neg = natural_gains_closed_form(0.0, -10.0, -2.0, 1.0, 0.1);
  EXPECT_LT(rel(neg.g1, -std::sqrt(1.0 / 0.1)), 4 * kEps);  // sign(b)
  expect_invalid([] { natural_gains_closed_form(0.0, -10.0, 1.0, 0.0, 0.1); },
                 {"natural_gains_closed_form", "q = 0", "expected", "> 0"});
  // The general solver detects the same defect on its own.
  expect_invalid(
      [] {
        care_solve(modal_state_matrix(0.0, -10.0), modal_input_vector(1.0),
                   natural_weight_matrix(0.0), 0.1);
      },
      {"care_solve", "imaginary axis", "detectable"});
}

// The sign of b: the loop only sees b g, so g(-b) = -g(b) exactly (the formulas are odd in b).
TEST(NaturalControl, NegativeBFlipsTheGains) {
  const NaturalGains p = natural_gains_closed_form(5.0, -10.0, 2.0, 25.0, 0.1);
  const NaturalGains m = natural_gains_closed_form(5.0, -10.0, -2.0, 25.0, 0.1);
  EXPECT_DOUBLE_EQ(m.g1, -p.g1);
  EXPECT_DOUBLE_EQ(m.g2, -p.g2);
  EXPECT_DOUBLE_EQ(m.g3, -p.g3);
  const NaturalGains r = natural_gains_riccati(5.0, -10.0, -2.0, 25.0, 0.1);
  EXPECT_LT(rel(r.g2, m.g2), 1e-8);
}

// The classical law (the '+' points of Fig. 4) equals the 2-state Riccati solution.
// Tolerance 1e-10: both are accurate to ~1e-14; the classical gains are O(1..100).
TEST(NaturalControl, ClassicalGainsEqualTwoStateRiccati) {
  for (double w : kOmegas)
    for (double R : kRs) {
      const double q = eq36_q(w);
      const ClassicalGains c = classical_natural_gains(w, q, R);
      Eigen::MatrixXd A(2, 2), B(2, 1), Q(2, 2);
      A << 0, 1, -w * w, 0;
      B << 0, 1;
      Q << q, 0, 0, 1;
      const Eigen::MatrixXd K = care_solve(A, B, Q, X1(R));
      EXPECT_LT(rel(c.g1, K(0, 1) / R), 1e-10) << where(w, 0, q, R);
      EXPECT_LT(rel(c.g2, K(1, 1) / R), 1e-10) << where(w, 0, q, R);
      EXPECT_LT(care_relative_residual(A, B, Q, X1(R), K), 1e-13);
      // Closed loop s^2 + g2 s + w^2 + g1: stable as both coefficients are > 0.
      EXPECT_GT(c.g2, 0.0);
      EXPECT_GT(c.g1, 0.0);
    }
}

// The limit a -> -infinity. With b fixed the actuator's DC gain -b/a vanishes, so the
// meaningful limit keeps the DC gain at 1: b = -a = lambda, then f -> f_c and the index is
// the classical one with the same R. Expanding the quartic of Eq. 41b in 1/lambda gives
//   g1 = g1_classical exactly (Eq. 41a: (a w^2 + d)/b = sqrt(w^4 + q/R) - w^2 for b = -a),
//   b g3 = g2_classical - 1/(2 R lambda) + O(1/lambda^2)  (so g3 -> 0 like g2_c / lambda),
//   g2 = g2_classical + g1_classical / lambda + O(1/lambda^2).
// Tested: g1 to 4 ulp, and the two first-order remainders
//   E2 = lambda (g2 - g2_c) - g1_c,  E3 = lambda (lambda g3 - g2_c) + 1/(2R)
// are O(1/lambda): each decade of lambda divides them by 10 (ratio within [0.08, 0.125]; the
// measured ratios are 0.100-0.105 from lambda = 100 up, rounding is ~1e-11 of E at 1e5).
TEST(NaturalControl, FastActuatorLimitIsClassicalNaturalControl) {
  const double R = 0.1;
  for (double w : {0.0, 2.0, 20.0}) {
    const double q = eq36_q(w);
    const ClassicalGains c = classical_natural_gains(w, q, R);
    double prevE2 = 0.0, prevE3 = 0.0;
    for (double lambda : {1e2, 1e3, 1e4, 1e5}) {
      const NaturalGains g = natural_gains_closed_form(w, -lambda, lambda, q, R);
      EXPECT_LT(rel(g.g1, c.g1), 4 * kEps) << "w=" << w << " lambda=" << lambda;
      const double E2 = lambda * (g.g2 - c.g2) - c.g1;
      const double E3 = lambda * (lambda * g.g3 - c.g2) + 1.0 / (2.0 * R);
      if (lambda > 1e2) {
        EXPECT_GT(E2 / prevE2, 0.08) << "w=" << w << " lambda=" << lambda;
        EXPECT_LT(E2 / prevE2, 0.125) << "w=" << w << " lambda=" << lambda;
        EXPECT_GT(E3 / prevE3, 0.08) << "w=" << w << " lambda=" << lambda;
        EXPECT_LT(E3 / prevE3, 0.125) << "w=" << w << " lambda=" << lambda;
      }
      prevE2 = E2;
      prevE3 = E3;
    }
    // At lambda = 1e5 the gains are the classical ones to ~1e-5 relative.
    const NaturalGains g = natural_gains_closed_form(w, -1e5, 1e5, q, R);
    EXPECT_LT(rel(g.g2, c.g2), 1e-4);
    EXPECT_LT(rel(1e5 * g.g3, c.g2), 1e-4);
  }
}

TEST(NaturalControl, RejectsBadInput) {
  expect_invalid([] { natural_gains_closed_form(-1.0, -10.0, 1.0, 1.0, 0.1); },
                 {"natural_gains_closed_form", "omega = -1", ">= 0"});
  expect_invalid([] { natural_gains_closed_form(1.0, NAN, 1.0, 1.0, 0.1); }, {"a = nan", "finite"});
  expect_invalid([] { natural_gains_closed_form(1.0, -10.0, 0.0, 1.0, 0.1); },
                 {"b = 0", "nonzero"});
  expect_invalid([] { natural_gains_riccati(1.0, -10.0, 1.0, -2.0, 0.1); },
                 {"natural_gains_riccati", "q = -2", "> 0"});
  expect_invalid([] { natural_gains_closed_form(1.0, -10.0, 1.0, 1.0, 0.0); }, {"R = 0", "> 0"});
  expect_invalid([] { classical_natural_gains(1.0, 1.0, -0.5); },
                 {"classical_natural_gains", "R = -0.5"});
}

// ---------------------------------------------------------------------------------------
// The general Riccati solver.

// Decoupled scalar problems have K_ii = r (a + sqrt(a^2 + q/r)) (b = 1): a diagonal 3x3 with
// one unstable, one stable and one marginal state, and equal (repeated) closed-loop poles.
TEST(Riccati, SolvesDecoupledProblemsExactly) {
  const Eigen::Vector3d a(2.0, -3.0, 0.0), q(1.0, 4.0, 9.0), r(0.5, 1.0, 2.0);
  Eigen::MatrixXd A = a.asDiagonal(), B = Eigen::MatrixXd::Identity(3, 3);
  Eigen::MatrixXd Q = q.asDiagonal(), R = r.asDiagonal();
  const Eigen::MatrixXd K = care_solve(A, B, Q, R);
  for (int i = 0; i < 3; ++i) {
    const double expect = r(i) * (a(i) + std::sqrt(a(i) * a(i) + q(i) / r(i)));
    EXPECT_LT(rel(K(i, i), expect), 1e-13);  // O(1) numbers, backward-stable solver
    for (int j = 0; j < 3; ++j) {
      if (j != i) {
        EXPECT_LT(std::fabs(K(i, j)), 1e-13);
      }
    }
  }
  // Repeated Hamiltonian eigenvalues (+-sqrt(2) twice): identical decoupled states.
  Eigen::MatrixXd A2 = -Eigen::MatrixXd::Identity(2, 2), I2 = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd K2 = care_solve(A2, I2, I2, I2);
  EXPECT_LT((K2 - (std::sqrt(2.0) - 1.0) * I2).norm(), 1e-13);
}

// A defective Hamiltonian: the double integrator with Q = diag(1, 2), R = 1 has the double
// closed-loop pole s = -1 (s^2 + 2 s + 1), a Jordan block, where eigenvectors are
// unreliable. Exact solution K = [[2, 1], [1, 2]]; the Newton steps restore full accuracy.
TEST(Riccati, DefectiveHamiltonianDoublePole) {
  Eigen::MatrixXd A(2, 2), B(2, 1), Q(2, 2), Kx(2, 2);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Q << 1, 0, 0, 2;
  Kx << 2, 1, 1, 2;
  const Eigen::MatrixXd K = care_solve(A, B, Q, X1(1.0));
  // O(1) entries; 1e-12 excludes the ~1e-8 error of eigenvectors at a Jordan block.
  EXPECT_LT((K - Kx).norm(), 1e-12);
  // The triple integrator with Q = diag(1, 3, 3): closed loop (s + 1)^3, a Jordan block of
  // order 3 (the symmetric root locus s^6 - 3 s^4 + 3 s^2 - 1 = (s^2 - 1)^3), gains (1, 3, 3)
  // and K = [[3, 3, 1], [3, 8, 3], [1, 3, 3]].
  Eigen::MatrixXd A3 = Eigen::MatrixXd::Zero(3, 3), B3 = Eigen::MatrixXd::Zero(3, 1);
  Eigen::MatrixXd Q3 = Eigen::MatrixXd::Zero(3, 3), K3x(3, 3);
  A3(0, 1) = A3(1, 2) = B3(2, 0) = 1.0;
  Q3.diagonal() << 1, 3, 3;
  K3x << 3, 3, 1, 3, 8, 3, 1, 3, 3;
  EXPECT_LT((care_solve(A3, B3, Q3, X1(1.0)) - K3x).norm(), 1e-12);
}

// A coupled multi-input problem: small residual and a Hurwitz closed loop.
TEST(Riccati, CoupledMultiInputProblem) {
  Eigen::MatrixXd A(4, 4), B(4, 2), Q = Eigen::MatrixXd::Identity(4, 4), R(2, 2);
  A << 0, 1, 0, 0, -4, -0.1, 2, 0, 0, 0, 0, 1, 2, 0, -9, -0.2;
  B << 0, 0, 1, 0, 0, 0, 0.5, 1;
  R << 2, 0.5, 0.5, 1;
  const Eigen::MatrixXd K = care_solve(A, B, Q, R);
  EXPECT_LT(care_relative_residual(A, B, Q, R, K), 1e-14);
  EXPECT_LT((K - K.transpose()).norm(), 1e-14 * K.norm());
  const Eigen::MatrixXd Acl = A - B * R.llt().solve(B.transpose() * K);
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(Acl, false).eigenvalues();
  for (int i = 0; i < 4; ++i) EXPECT_LT(ev(i).real(), 0.0);
}

TEST(Riccati, RejectsBadInput) {
  const Eigen::Matrix3d A = modal_state_matrix(1.0, -10.0);
  const Eigen::Vector3d B = modal_input_vector(1.0);
  const Eigen::Matrix3d Q = natural_weight_matrix(1.0);
  expect_invalid([&] { care_solve(A, B, Q, 0.0); }, {"care_solve", "R = 0"});
  expect_invalid([&] { care_solve(A, B, Q, -1.0); }, {"R = -1", "> 0"});
  Eigen::Matrix3d Qa = Q;
  Qa(0, 1) = 1.0;
  expect_invalid([&] { care_solve(A, B, Qa, 0.1); }, {"Q", "symmetric"});
  expect_invalid(
      [&] {
        care_solve(Eigen::MatrixXd(A), Eigen::MatrixXd::Ones(2, 1), Eigen::MatrixXd(Q), X1(1.0));
      },
      {"B = 2x1", "3 rows"});
  // Not stabilizable: an uncontrollable unstable state.
  Eigen::MatrixXd Au(2, 2), Bu(2, 1);
  Au << 1, 0, 0, -1;
  Bu << 0, 1;
  expect_invalid([&] { care_solve(Au, Bu, Eigen::MatrixXd::Identity(2, 2), X1(1.0)); },
                 {"care_solve", "no stabilizing solution", "stabilizable"});
}

// ---------------------------------------------------------------------------------------
// Pole allocation.

// Roots of Eq. 45 under the Eq. 48 gains equal {alpha +- i beta, gamma}. Tolerance 1e-9
// times max(1, |s|): the coefficients of Eq. 45 carry a rounding of ~eps |a| w^2 (~1e-9 at
// 80 Hz, a = -50), which moves a simple root by that over |p'(s)| >= ~1e2 here, and the
// polished roots are accurate to a few ulp of the coefficients.
TEST(PoleAllocation, PlacesThePolesOfEq46) {
  struct P {
    double alpha, beta, gamma;
  };
  const std::vector<P> poles = {
      {-0.1, 1.0, -10.0}, {-1.0, 5.0, -3.0}, {-0.05, 0.3, -20.0}, {-2.0, 40.0, -50.0}};
  int cases = 0;
  for (double w : kOmegas)
    for (double a : kAs)
      for (const P& p : poles)
        for (double b : {1.0, -0.5}) {
          const double beta = p.beta * (1.0 + w);  // frequencies up to and beyond omega
          const PoleGains g = pole_allocation_gains(w, a, b, p.alpha, beta, p.gamma);
          const Eigen::Vector3cd s = closed_loop_poles(w, a, b, g);
          const std::vector<std::complex<double>> want = {
              {p.alpha, -std::fabs(beta)}, {p.gamma, 0.0}, {p.alpha, std::fabs(beta)}};
          // closed_loop_poles sorts by imaginary part: alpha - i|beta|, gamma, alpha + i|beta|.
          for (int i = 0; i < 3; ++i) {
            EXPECT_LT(std::abs(s(i) - want[i]), 1e-9 * std::max(1.0, std::abs(want[i])))
                << "w=" << w << " a=" << a << " b=" << b << " pole " << i;
          }
          // Eq. 47: the coefficients of (s - alpha - i beta)(s - alpha + i beta)(s - gamma).
          const Eigen::Vector3d c = closed_loop_coefficients(w, a, b, g);
          const double r2 = p.alpha * p.alpha + beta * beta;
          EXPECT_NEAR(c(0), -p.gamma - 2 * p.alpha, 1e-12 * (std::fabs(a) + 100));
          EXPECT_NEAR(c(1), 2 * p.gamma * p.alpha + r2, 1e-12 * (w * w + r2 + 100));
          EXPECT_NEAR(c(2), -p.gamma * r2, 1e-12 * (std::fabs(a) * w * w + 100 * r2));
          ++cases;
        }
  EXPECT_EQ(cases, 7 * 4 * 4 * 2);
}

TEST(PoleAllocation, RejectsNonDecayingPoles) {
  expect_invalid([] { pole_allocation_gains(1.0, -10.0, 1.0, 0.0, 1.0, -5.0); },
                 {"pole_allocation_gains", "alpha = 0", "< 0", "decay"});
  expect_invalid([] { pole_allocation_gains(1.0, -10.0, 1.0, 0.5, 1.0, -5.0); },
                 {"alpha = 0.5", "< 0"});
  expect_invalid([] { pole_allocation_gains(1.0, -10.0, 1.0, -0.5, 1.0, 0.0); },
                 {"gamma = 0", "< 0"});
  expect_invalid([] { pole_allocation_gains(1.0, -10.0, 1.0, -0.5, 1.0, 2.0); },
                 {"gamma = 2", "< 0"});
  expect_invalid([] { pole_allocation_gains(1.0, -10.0, 0.0, -0.5, 1.0, -2.0); }, {"b = 0"});
  expect_invalid([] { pole_allocation_gains(1.0, -10.0, 1.0, -0.5, INFINITY, -2.0); },
                 {"beta = inf"});
}

// ---------------------------------------------------------------------------------------
// Uniform damping control.

// Eq. 61 with gamma = a is Eq. 62 for every mode: g1 = ((a - a) w^2 - a alpha^2)/b loses its
// omega dependence exactly (a - a = 0 in floating point), so g1 and g2 are equal to the
// last bit; g3 = (a - 2 alpha - a)/b rounds a - 2 alpha first (4 ulp of |a|). The printed Eq. 62a
// (-alpha^2/b) is wrong unless a = 1: with it the constant term of Eq. 45 becomes -alpha^2 - a w^2
// instead of -a (alpha^2 + w^2).
TEST(Udc, GammaEqualsAGivesModeIndependentGains) {
  const double alpha = -0.3, a = -10.0, b = 1.0;
  const UdcGains u = udc_uniform_gains(alpha, a, b);
  EXPECT_EQ(u.g1, -a * alpha * alpha / b);
  EXPECT_EQ(u.g2, (2 * a * alpha + alpha * alpha) / b);
  EXPECT_EQ(u.g3, -2 * alpha / b);
  for (double w : kOmegas) {
    const UdcGains g = udc_gains(alpha, a, b, a, w);
    EXPECT_EQ(g.g1, u.g1) << w;
    EXPECT_EQ(g.g2, u.g2) << w;
    EXPECT_NEAR(g.g3, u.g3, 4 * kEps * std::fabs(a / b)) << w;
  }
  const UdcGains printed{-alpha * alpha / b, u.g2, u.g3};
  const Eigen::Vector3cd s = closed_loop_poles(2.0, a, b, printed);
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double d = std::min({std::abs(s(i) - std::complex<double>(alpha, 2.0)),
                               std::abs(s(i) - std::complex<double>(alpha, -2.0)),
                               std::abs(s(i) - std::complex<double>(a, 0.0))});
    worst = std::max(worst, d);
  }
  EXPECT_GT(worst, 1e-3);
}

// With the Eq. 62 gains every mode's closed loop (Eq. 45) has the poles alpha +- i w_r and a:
// (s^2 - 2 alpha s + alpha^2 + w^2)(s - a). Tolerance 1e-9 max(1, |s|) as for pole allocation.
TEST(Udc, EveryModeDecaysAtAlphaWithItsNaturalFrequency) {
  for (double a : kAs)
    for (double alpha : {-0.05, -0.5, -2.0})
      for (double w : kOmegas) {
        const UdcGains g = udc_uniform_gains(alpha, a, 1.0);
        const Eigen::Vector3cd s = closed_loop_poles(w, a, 1.0, g);
        const std::complex<double> want[3] = {{alpha, -w}, {a, 0.0}, {alpha, w}};
        // A rigid mode (w = 0) gets the double pole alpha, computable only to ~sqrt(eps):
        // with coefficients O(100) a perturbation of 1e-13 moves it by sqrt(1e-13 / |a -
        // alpha|) < 1e-6. There the exact check is on the coefficients of (s - alpha)^2 (s - a).
        const double tol = w == 0.0 ? 1e-6 : 1e-9;
        for (int i = 0; i < 3; ++i) {
          double best = 1e300;
          for (const auto& t : want) best = std::min(best, std::abs(s(i) - t));
          EXPECT_LT(best, tol * std::max(1.0, std::abs(s(i))))
              << "a=" << a << " alpha=" << alpha << " w=" << w;
        }
        const Eigen::Vector3d c = closed_loop_coefficients(w, a, 1.0, g);
        const double r2 = alpha * alpha + w * w;
        EXPECT_NEAR(c(0), -2 * alpha - a, 4 * kEps * std::fabs(a));
        EXPECT_NEAR(c(1), r2 + 2 * a * alpha, 8 * kEps * (w * w + std::fabs(2 * a * alpha)));
        EXPECT_NEAR(c(2), -a * r2, 8 * kEps * std::fabs(a) * r2);
      }
  // Eq. 61 with gamma != a: poles alpha +- i w_r and gamma.
  const double w = 7.0, a = -10.0, alpha = -0.4, gamma = -25.0;
  const Eigen::Vector3cd s = closed_loop_poles(w, a, 1.0, udc_gains(alpha, a, 1.0, gamma, w));
  EXPECT_LT(std::abs(s(0) - std::complex<double>(alpha, -w)), 1e-12 * w);
  EXPECT_LT(std::abs(s(1) - std::complex<double>(gamma, 0.0)), 1e-12 * std::fabs(gamma));
  EXPECT_LT(std::abs(s(2) - std::complex<double>(alpha, w)), 1e-12 * w);
}

// Deterministic pseudo-random numbers in [-1, 1) (splitmix64), for test matrices.
struct Rng {
  std::uint64_t s;
  double operator()() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
  }
  Eigen::VectorXd vec(int n) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = (*this)();
    return v;
  }
  Eigen::MatrixXd spd(int n, double shift) {
    Eigen::MatrixXd L(n, n);
    for (int i = 0; i < n * n; ++i) L(i) = (*this)();
    return L * L.transpose() + shift * Eigen::MatrixXd::Identity(n, n);
  }
};

// Eq. 64 is Eq. 60 with the off-diagonal mass terms dropped: for a diagonal M the two agree
// (the same products and sums, the zero terms add exactly: 4 ulp); for a consistent
// (non-diagonal) M they differ by exactly the off-diagonal part.
TEST(Udc, DecentralizedEqualsCentralizedForDiagonalMass) {
  Rng rng{7};
  const int n = 12;
  const UdcGains g = udc_uniform_gains(-0.5, -10.0, 1.0);
  const Eigen::VectorXd m = rng.vec(n).array() + 2.0;  // masses in [1, 3) slug
  const Eigen::MatrixXd M = m.asDiagonal();
  const Eigen::VectorXd x = rng.vec(n), xd = rng.vec(n), xdd = rng.vec(n);
  const Eigen::VectorXd Fc = udc_centralized(M, x, xd, xdd, g);
  for (int i = 0; i < n; ++i) {
    EXPECT_DOUBLE_EQ(Fc(i), udc_decentralized(m(i), x(i), xd(i), xdd(i), g)) << i;
  }
  const Eigen::MatrixXd Mc = rng.spd(n, 1.0);
  const Eigen::VectorXd Fcc = udc_centralized(Mc, x, xd, xdd, g);
  const Eigen::VectorXd v = x * g.g1 + xd * g.g2 + xdd * g.g3;
  Eigen::VectorXd Fdec(n);
  for (int i = 0; i < n; ++i) Fdec(i) = udc_decentralized(Mc(i, i), x(i), xd(i), xdd(i), g);
  const Eigen::MatrixXd off = Mc - Eigen::MatrixXd(Mc.diagonal().asDiagonal());
  EXPECT_LT((Fcc - Fdec + off * v).norm(), 1e-12 * Fcc.norm());
  EXPECT_GT((Fcc - Fdec).norm(), 0.1 * Fcc.norm());  // the approximation is not trivial
}

// Eq. 60 realizes the modal law Eq. 58: with x = X u (X^T M X = I), X^T F_c = f_c =
// -(u g1 + u_dot g2 + u_ddot g3) for every modeled mode. Tolerance 1e-12 relative:
// X^T M X = I holds to ~1e-15 for this well-conditioned M.
TEST(Udc, CentralizedLawIsTheModalLaw) {
  Rng rng{11};
  const int N = 12, n = 5;
  const Eigen::MatrixXd M = rng.spd(N, 3.0), K = rng.spd(N, 0.5);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(K, M);
  const Eigen::MatrixXd X = ges.eigenvectors().leftCols(n);
  const UdcGains g = udc_uniform_gains(-0.2, -10.0, 1.0);
  const Eigen::VectorXd u = rng.vec(n), ud = rng.vec(n), udd = rng.vec(n);
  const Eigen::VectorXd Fc = udc_centralized(M, X * u, X * ud, X * udd, g);
  const Eigen::VectorXd fc = -(u * g.g1 + ud * g.g2 + udd * g.g3);  // Eq. 58
  EXPECT_LT((X.transpose() * Fc - fc).norm(), 1e-12 * fc.norm());
}

TEST(Udc, EquivalentRAndInputChecks) {
  EXPECT_DOUBLE_EQ(udc_equivalent_R(-10.0, 1.0, -0.5), 1.0 / (2 * 100 * 0.25));  // Eq. 63
  expect_invalid([] { udc_uniform_gains(0.0, -10.0, 1.0); }, {"udc_uniform_gains", "alpha = 0"});
  expect_invalid([] { udc_uniform_gains(-0.1, 1.0, 1.0); }, {"a = 1", "< 0"});
  expect_invalid([] { udc_gains(-0.1, -10.0, 1.0, 0.0, 1.0); }, {"udc_gains", "gamma = 0"});
  expect_invalid([] { udc_gains(0.2, -10.0, 1.0, -3.0, 1.0); }, {"alpha = 0.2"});
  expect_invalid([] { udc_gains(-0.2, -10.0, 1.0, -3.0, -1.0); }, {"omega = -1"});
  expect_invalid([] { udc_equivalent_R(-10.0, 1.0, 0.0); }, {"udc_equivalent_R", "alpha = 0"});
  expect_invalid([] { udc_decentralized(0.0, 1, 1, 1, UdcGains{}); }, {"m_il = 0", "> 0"});
  const UdcGains g{1, 1, 1};
  expect_invalid(
      [&] {
        udc_centralized(Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Zero(3),
                        Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(3), g);
      },
      {"udc_centralized", "x_dot.size() = 2", "3"});
  expect_invalid(
      [&] {
        udc_centralized(Eigen::MatrixXd::Identity(3, 2), Eigen::VectorXd::Zero(3),
                        Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3), g);
      },
      {"M = 3x2", "square"});
}

// Eq. 63 says UDC approximates natural control (q = w^2, Eq. 36) with R = b^2/(2 a^2
// alpha^2) when |alpha| << w_r. Expanding the closed form in alpha (c = b^2/R = 2 a^2
// alpha^2), natural control gives
//   g1_nat = g1_udc (1 - alpha^2/(2 w^2) + ...),
//   g2_nat / g2_udc -> |a| / sqrt(a^2 + w^2),  g3_nat / g3_udc -> |a| / sqrt(a^2 + w^2)
// with corrections O(|alpha| / |a|): the closed-loop decay rate of natural control is
// alpha |a| / sqrt(a^2 + w^2). So Eq. 63 needs the actuator to be fast as well, |a| >> w_r
// (then the ratio is 1 - w^2/(2 a^2)); the paper states only |alpha| << w_r.
// Tested bound on each relative gain difference: 2 (w^2/(2a^2) + |alpha/a| + alpha^2/(2w^2)),
// twice the sum of the three first-order terms (measured: at most 0.6 of the bound).
TEST(Udc, ApproachesNaturalControlForSlowDecayAndFastActuator) {
  for (double a : {-2000.0, -1e4})
    for (double alpha : {-0.01, -0.05})
      for (double w : {2.0, 5.0, 10.0, 40.0}) {
        const double R = udc_equivalent_R(a, 1.0, alpha);
        const NaturalGains n = natural_gains_closed_form(w, a, 1.0, w * w, R);
        const UdcGains u = udc_uniform_gains(alpha, a, 1.0);
        const double bound =
            2.0 * (w * w / (2 * a * a) + std::fabs(alpha / a) + alpha * alpha / (2 * w * w));
        EXPECT_LT(rel(n.g1, u.g1), bound) << "a=" << a << " alpha=" << alpha << " w=" << w;
        EXPECT_LT(rel(n.g2, u.g2), bound) << "a=" << a << " alpha=" << alpha << " w=" << w;
        EXPECT_LT(rel(n.g3, u.g3), bound) << "a=" << a << " alpha=" << alpha << " w=" << w;
      }
}

// With the paper's actuator (a = -10) and |alpha| << w the gains g2, g3 differ by the factor
// |a| / sqrt(a^2 + w^2) (0.45 at w = 20 rad/s): Eq. 63 alone is not enough. Bound on the
// deviation of the ratio from the first-order prediction: 2 (|alpha/a| + alpha^2/(2 w^2)).
TEST(Udc, SlowActuatorRatioIsFirstOrderPrediction) {
  const double a = -10.0;
  for (double alpha : {-1e-3, -1e-4})
    for (double w : {1.0, 5.0, 20.0, 100.0, 500.0}) {
      const double R = udc_equivalent_R(a, 1.0, alpha);
      const NaturalGains n = natural_gains_closed_form(w, a, 1.0, w * w, R);
      const UdcGains u = udc_uniform_gains(alpha, a, 1.0);
      const double ratio = std::fabs(a) / std::hypot(a, w);
      const double bound = 2.0 * (std::fabs(alpha / a) + alpha * alpha / (2 * w * w));
      EXPECT_LT(rel(n.g1 / u.g1, 1.0), bound) << "alpha=" << alpha << " w=" << w;
      EXPECT_LT(rel(n.g2 / u.g2, ratio), bound) << "alpha=" << alpha << " w=" << w;
      EXPECT_LT(rel(n.g3 / u.g3, ratio), bound) << "alpha=" << alpha << " w=" << w;
    }
  const double R = udc_equivalent_R(a, 1.0, -1e-3);
  const NaturalGains n = natural_gains_closed_form(20.0, a, 1.0, 400.0, R);
  EXPECT_LT(n.g3 / udc_uniform_gains(-1e-3, a, 1.0).g3, 0.5);
}

}  // namespace
}  // namespace scole
