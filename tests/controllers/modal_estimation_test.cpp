// Tests of modal estimation and modal force implementation (Sec. VI.d, Eq. 49-55) on a
// small synthetic structure: random SPD M and K of order 12, mass-normalized modes from the
// generalized eigenproblem K x = lambda M x.
#include "controllers/modal_estimation.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace scole {
namespace {

using Idx = std::vector<Eigen::Index>;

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

// Deterministic pseudo-random numbers in [-1, 1) (splitmix64).
struct Rng {
  std::uint64_t s;
  double operator()() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
  }
  Eigen::VectorXd vec(Eigen::Index n) {
    Eigen::VectorXd v(n);
    for (Eigen::Index i = 0; i < n; ++i) v(i) = (*this)();
    return v;
  }
  Eigen::MatrixXd spd(Eigen::Index n, double shift) {
    Eigen::MatrixXd L(n, n);
    for (Eigen::Index i = 0; i < n * n; ++i) L(i) = (*this)();
    return L * L.transpose() + shift * Eigen::MatrixXd::Identity(n, n);
  }
};

// The structure: consistent (full) mass matrix, all 12 modes mass-normalized (X^T M X = I),
// the first 6 "modeled".
struct Structure {
  Eigen::MatrixXd M, K, X_all, X;
  explicit Structure(std::uint64_t seed, Eigen::Index N = 12, Eigen::Index n = 6) {
    Rng rng{seed};
    M = rng.spd(N, 2.0);
    K = rng.spd(N, 0.5);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(K, M);
    X_all = ges.eigenvectors();
    X = X_all.leftCols(n);
  }
};

double cond(const Eigen::MatrixXd& B) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(B);
  const Eigen::VectorXd& s = svd.singularValues();
  return s(0) / s(s.size() - 1);
}

const double kEps = 2.220446049250313e-16;

TEST(ModalEstimation, StructureIsMassNormalized) {
  const Structure st(1);
  // X^T M X = I (Eq. 24d) to rounding: cond(M) ~ 10, entries O(1), so 1e-13 is ~500 ulp.
  EXPECT_LT((st.X_all.transpose() * st.M * st.X_all - Eigen::MatrixXd::Identity(12, 12)).norm(),
            1e-13);
}

// Eq. 51: u = X^T M x recovers u exactly from full x = X u, and rejects the unmodeled modes
// completely (orthogonality): distributed sensing has no observation spillover. Tolerance
// 1e-13 relative: the error is that of X^T M X = I above.
TEST(ModalEstimation, ModalFilterRecoversModalCoordinates) {
  const Structure st(2);
  Rng rng{20};
  const Eigen::VectorXd u = rng.vec(6), v = rng.vec(6);
  const Eigen::MatrixXd F = modal_filter(st.X, st.M);
  ASSERT_EQ(F.rows(), 6);
  ASSERT_EQ(F.cols(), 12);
  EXPECT_LT((F * (st.X * u) - u).norm(), 1e-13 * u.norm());
  const Eigen::VectorXd x = st.X * u + st.X_all.rightCols(6) * v;  // with unmodeled modes
  EXPECT_LT((F * x - u).norm(), 1e-13 * x.norm());
  const Eigen::VectorXd u_all = modal_filter(st.X_all, st.M) * x;
  EXPECT_LT((u_all.tail(6) - v).norm(), 1e-13 * x.norm());
  expect_invalid([&] { modal_filter(st.X.topRows(10), st.M); },
                 {"modal_filter", "X = 10x6", "12 rows"});
  expect_invalid([&] { modal_filter(st.X, st.M.leftCols(11)); }, {"M = 12x11", "square"});
}

// Eq. 54: with s >= c sensors and x in the span of the c modeled modes, u = B_s^+ x_s is
// exact. Tolerance: 10 eps cond(B_s) relative, the forward error bound of a backward-stable
// least-squares solve of a consistent system.
TEST(ModalEstimation, PseudoInverseExactInModeledSpan) {
  const Structure st(3);
  Rng rng{30};
  const Eigen::VectorXd u = rng.vec(6);
  const Eigen::VectorXd x = st.X * u;
  for (const Idx& sensors :
       {Idx{0, 2, 3, 5, 7, 8, 10, 11}, Idx{1, 3, 4, 6, 9, 11}, Idx{0, 1, 2, 3, 4, 5, 6, 7, 8}}) {
    const PseudoInverseEstimator est = PseudoInverseEstimator::from_sensor_dofs(st.X, sensors);
    EXPECT_EQ(est.sensors(), static_cast<Eigen::Index>(sensors.size()));
    EXPECT_EQ(est.modes(), 6);
    EXPECT_TRUE(est.full_column_rank());
    const Eigen::MatrixXd B_s = select_rows(st.X, sensors);
    const Eigen::VectorXd x_s = select_rows(x, sensors);
    const double tol = 10 * kEps * cond(B_s);
    EXPECT_LT((est.estimate(x_s) - u).norm(), tol * u.norm()) << "cond " << cond(B_s);
    // The constructor from B_s gives the same estimator.
    EXPECT_LT((PseudoInverseEstimator(B_s).pseudo_inverse() - est.pseudo_inverse()).norm(),
              1e-14 * est.pseudo_inverse().norm());
  }
}

// s < c: rank(B_s) = s < c, the estimate is the minimum-norm solution of B_s u = x_s, not u.
TEST(ModalEstimation, PseudoInverseWithTooFewSensorsIsMinimumNorm) {
  const Structure st(4);
  Rng rng{40};
  const Eigen::VectorXd u = rng.vec(6);
  const Idx sensors{0, 4, 8, 11};
  const PseudoInverseEstimator est = PseudoInverseEstimator::from_sensor_dofs(st.X, sensors);
  EXPECT_EQ(est.rank(), 4);
  EXPECT_FALSE(est.full_column_rank());
  const Eigen::MatrixXd B_s = select_rows(st.X, sensors);
  const Eigen::VectorXd x_s = B_s * u;
  const Eigen::VectorXd uh = est.estimate(x_s);
  EXPECT_LT((B_s * uh - x_s).norm(), 1e-12 * x_s.norm());  // consistent
  EXPECT_GT((uh - u).norm(), 1e-3 * u.norm());             // but not the true u
  // Minimum norm: uh is in the row space of B_s, i.e. uh = B_s^T y.
  const Eigen::VectorXd y = (B_s * B_s.transpose()).ldlt().solve(x_s);
  EXPECT_LT((uh - B_s.transpose() * y).norm(), 1e-12 * uh.norm());
}

// Eq. 55: the observation spillover matrix is B_ns B_s^+, equal to B_ns (B_s^T B_s)^-1 B_s^T
// for full column rank; it assigns the true x_ns when x lies in the modeled span and misses
// by (X_ns,r - S X_s,r) v when unmodeled modes v are present.
TEST(ModalEstimation, ObservationSpilloverMatrix) {
  const Structure st(5);
  Rng rng{50};
  const Idx sensors{0, 2, 3, 5, 7, 8, 10, 11};
  const Idx rest = complement_dofs(12, sensors);
  EXPECT_EQ(rest, (Idx{1, 4, 6, 9}));
  const Eigen::MatrixXd B_s = select_rows(st.X, sensors), B_ns = select_rows(st.X, rest);
  const PseudoInverseEstimator est(B_s);
  const Eigen::MatrixXd S = est.observation_spillover(B_ns);
  ASSERT_EQ(S.rows(), 4);
  ASSERT_EQ(S.cols(), 8);
  const Eigen::MatrixXd S_ne =
      B_ns * (B_s.transpose() * B_s).ldlt().solve(B_s.transpose());  // normal equations
  // The normal equations square cond(B_s): compare with eps cond^2 margin.
  const double tol = 10 * kEps * cond(B_s) * cond(B_s);
  EXPECT_LT((S - S_ne).norm(), tol * S.norm());
  const Eigen::VectorXd u = rng.vec(6), v = rng.vec(6);
  const Eigen::VectorXd x = st.X * u;
  EXPECT_LT((S * select_rows(x, sensors) - select_rows(x, rest)).norm(), 1e-12 * x.norm());
  const Eigen::MatrixXd X_r = st.X_all.rightCols(6);
  const Eigen::VectorXd x2 = x + X_r * v;
  const Eigen::VectorXd miss = select_rows(x2, rest) - S * select_rows(x2, sensors);
  const Eigen::VectorXd pred = (select_rows(X_r, rest) - S * select_rows(X_r, sensors)) * v;
  EXPECT_LT((miss - pred).norm(), 1e-12 * x2.norm());
  EXPECT_GT(miss.norm(), 1e-3 * x2.norm());
  expect_invalid([&] { est.observation_spillover(B_ns.leftCols(5)); },
                 {"observation_spillover", "B_ns = 4x5", "6 columns"});
  expect_invalid([&] { est.estimate(Eigen::VectorXd::Zero(7)); }, {"x_s.size() = 7", "8"});
}

// Inversion: F_a at p = 5 actuators realizes the c = 4 controlled modal forces exactly
// (1e-12 relative: cond(B_ac) eps with cond < 1e3), is the minimum-norm solution, and
// leaves spillover into the two uncontrolled modeled modes.
TEST(ModalEstimation, InversionRealizesControlledModalForcesExactly) {
  const Structure st(6);
  Rng rng{60};
  const Idx act{1, 4, 6, 9, 11};
  const Idx ctrl{0, 2, 3, 5};
  const InversionActuation inv(st.X, act, ctrl);
  const Eigen::VectorXd f_c = rng.vec(4);
  const Eigen::VectorXd F_a = inv.forces(f_c);
  ASSERT_EQ(F_a.size(), 5);
  Eigen::VectorXd F = Eigen::VectorXd::Zero(12);
  for (std::size_t i = 0; i < act.size(); ++i) F(act[i]) = F_a(static_cast<Eigen::Index>(i));
  const Eigen::VectorXd f = st.X.transpose() * F;  // Eq. 29b
  for (std::size_t j = 0; j < ctrl.size(); ++j) {
    EXPECT_NEAR(f(ctrl[j]), f_c(static_cast<Eigen::Index>(j)), 1e-12 * f_c.norm()) << j;
  }
  EXPECT_LT((inv.modal_forces(F_a) - f).norm(), 1e-14 * f.norm());
  EXPECT_GT(std::fabs(f(1)) + std::fabs(f(4)), 1e-3 * f_c.norm());  // control spillover
  Eigen::MatrixXd B_ac(5, 4);
  for (int j = 0; j < 4; ++j) B_ac.col(j) = select_rows(st.X, act).col(ctrl[j]);
  const Eigen::VectorXd F_min = B_ac * (B_ac.transpose() * B_ac).ldlt().solve(f_c);
  EXPECT_LT((F_a - F_min).norm(), 10 * kEps * cond(B_ac) * cond(B_ac) * F_a.norm());
  // p == c: the unique solution.
  const InversionActuation sq(st.X, Idx{0, 3, 7}, Idx{1, 2, 4});
  const Eigen::VectorXd g_c = rng.vec(3);
  const Eigen::VectorXd fa = sq.modal_forces(sq.forces(g_c));
  EXPECT_NEAR(fa(1), g_c(0), 1e-12);
  EXPECT_NEAR(fa(2), g_c(1), 1e-12);
  EXPECT_NEAR(fa(4), g_c(2), 1e-12);
}

// Projection with an actuator at every DOF is the distributed force of Eq. 50 and gives the
// modal forces exactly (X^T M X = I, 1e-13); with fewer actuators it is the rows of M X f_c,
// and the realized modal forces are only an approximation of f_c.
TEST(ModalEstimation, ProjectionActuation) {
  const Structure st(7);
  Rng rng{70};
  const Eigen::VectorXd f_c = rng.vec(6);
  Idx all(12);
  for (int i = 0; i < 12; ++i) all[i] = i;
  const ProjectionActuation full(st.M, st.X, all);
  const Eigen::VectorXd F = full.forces(f_c);
  const Eigen::VectorXd F_dist = distributed_actuation(st.M, st.X, f_c);
  EXPECT_LT((F - F_dist).norm(), 1e-14 * F.norm());
  EXPECT_LT((F - st.M * st.X * f_c).norm(), 1e-14 * F.norm());
  EXPECT_LT((st.X.transpose() * F - f_c).norm(), 1e-13 * f_c.norm());
  const Idx act{1, 4, 6, 9, 11};
  const ProjectionActuation proj(st.M, st.X, act);
  const Eigen::VectorXd F_a = proj.forces(f_c);
  Eigen::VectorXd Fp = Eigen::VectorXd::Zero(12);
  for (std::size_t i = 0; i < act.size(); ++i) {
    EXPECT_DOUBLE_EQ(F_a(static_cast<Eigen::Index>(i)), F_dist(act[i]));
    Fp(act[i]) = F_a(static_cast<Eigen::Index>(i));
  }
  EXPECT_GT((st.X.transpose() * Fp - f_c).norm(), 1e-2 * f_c.norm());
  expect_invalid(
      [&] {
        ProjectionActuation(st.M, st.X, Idx{1, 12});
      },
      {"ProjectionActuation", "actuator_dofs = {1, 12}", "out of range"});
  expect_invalid([&] { proj.forces(Eigen::VectorXd::Zero(5)); }, {"f_c.size() = 5", "6"});
}

// An actuator set that cannot realize the inversion. Two uncoupled substructures (block-
// diagonal M and K): the modes of one vanish at the DOFs of the other, so actuators on the
// first cannot produce a modal force in a mode of the second, however many there are.
TEST(ModalEstimation, RankDeficientActuatorSetThrows) {
  Rng rng{80};
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(12, 12), K = Eigen::MatrixXd::Zero(12, 12);
  M.topLeftCorner(6, 6) = rng.spd(6, 2.0);
  M.bottomRightCorner(6, 6) = rng.spd(6, 2.0);
  K.topLeftCorner(6, 6) = rng.spd(6, 0.5);
  K.bottomRightCorner(6, 6) = rng.spd(6, 0.5);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(K, M);
  const Eigen::MatrixXd X = ges.eigenvectors().leftCols(8);
  Eigen::Index in_first = -1, in_second = -1;  // one mode living on each substructure
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    if (X.col(j).tail(6).norm() < 1e-12 && in_first < 0) in_first = j;
    if (X.col(j).head(6).norm() < 1e-12 && in_second < 0) in_second = j;
  }
  ASSERT_GE(in_first, 0);
  ASSERT_GE(in_second, 0);
  const Idx act{0, 1, 2, 3, 4};  // all on the first substructure
  const Idx ctrl{in_first, in_second};
  expect_invalid(
      [&] { InversionActuation(X, act, ctrl); },
      {"InversionActuation", "actuator_dofs = {0, 1, 2, 3, 4}", "cannot realize the inversion",
       "rank 1 < 2", "{" + std::to_string(std::min(in_first, in_second)) + ", "});
  // Moving one actuator onto the second substructure makes it realizable.
  const InversionActuation ok(X, Idx{0, 1, 2, 3, 7}, ctrl);
  const Eigen::VectorXd f = ok.modal_forces(ok.forces(Eigen::Vector2d(1.0, -2.0)));
  EXPECT_NEAR(f(in_first), 1.0, 1e-12);
  EXPECT_NEAR(f(in_second), -2.0, 1e-12);

  const Structure st(8);
  expect_invalid(
      [&] {
        InversionActuation(st.X, Idx{0, 1}, Idx{0, 1, 2});
      },
      {"actuator_dofs = {0, 1}", "2 actuators cannot realize the inversion", "{0, 1, 2}"});
  expect_invalid(
      [&] {
        InversionActuation(st.X, Idx{0, 1, 2, 3, 4, 5, 6, 7}, Idx{0, 1, 2, 3, 4, 5, 6});
      },
      {"controlled_modes", "at most the 6 modeled modes", "7 are controlled"});
  expect_invalid(
      [&] {
        InversionActuation(st.X, Idx{0, 1, 2}, Idx{0, 6});
      },
      {"controlled_modes = {0, 6}", "out of range"});
  expect_invalid(
      [&] {
        InversionActuation(st.X, Idx{0, 1, 2}, Idx{1, 1});
      },
      {"controlled_modes = {1, 1}", "repeats"});
  expect_invalid([&] { InversionActuation(st.X, Idx{0, 1}, Idx{0}, 0.0); }, {"rank_tol = 0"});
}

}  // namespace
}  // namespace scole
