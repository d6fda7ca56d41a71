// The shipped SCOLE model: structure, mass properties, eigen-analysis, calibration, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>

#include "plant/calibrate.hpp"
#include "plant/fem.hpp"
#include "plant/lumped_mass.hpp"
#include "plant/modes.hpp"
#include "plant/scole_model.hpp"

namespace {

const std::string kModel = std::string(SCOLE_SOURCE_DIR) + "/models/scole.toml";

scole::ModelFile shipped() { return scole::load_model_file(kModel); }

Eigen::Matrix3d skew(const Eigen::Vector3d& c) {
  Eigen::Matrix3d x;
  x << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
  return x;
}

TEST(Model, ShippedModelMatchesTable1Within05Percent) {
  const scole::ModelFile mf = shipped();
  ASSERT_TRUE(mf.calibration.has_value()) << "the shipped model must carry its provenance";
  const auto fe = scole::assemble(scole::build_structure(mf.params));
  const auto ma = scole::modal_analysis(fe);
  const auto& t = scole::table1_hz();
  for (int i = 0; i < 6; ++i) EXPECT_LT(std::abs(ma.freq_hz(i)), 1e-3) << "rigid mode " << i;
  for (size_t i = 0; i < t.size(); ++i)
    EXPECT_LT(std::abs(ma.freq_hz(6 + i) - t[i]) / t[i], 5e-3) << "elastic mode " << i + 1;
  // The 180 deg rest-to-rest bang-bang roll at 60 ft-lb takes under 4 s (Sec. VII).
  const double T = 2 * std::sqrt(M_PI * ma.mass.inertia_cm_slugft2(0, 0) / 60.0);
  EXPECT_LT(T, 4.0);
}

TEST(Model, RigidBodyPropertiesEqualHandComputation) {
  const scole::ModelFile mf = shipped();
  const scole::Structure s = scole::build_structure(mf.params);
  const auto fe = scole::assemble(s);
  const scole::MassProperties mp = scole::mass_properties(fe);

  // By hand: each tube element is a uniform line mass rho A L at its midpoint with inertia
  // m L^2 / 12 across its axis and rho J L about it (consistent Hermite mass reproduces rigid
  // motion exactly and has no cross-section rotary inertia across the axis); the plate a body
  // at the origin with the box formula; joint masses points.
  double m = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_o = Eigen::Matrix3d::Zero();
  for (const auto& e : s.elements) {
    const Eigen::Vector3d p1 = s.nodes[e.n1].p_ft, p2 = s.nodes[e.n2].p_ft;
    const double L = (p2 - p1).norm();
    const auto& mat = s.materials.at(e.material);
    const double me = mat.rho_slug_per_ft3 * e.section.area_ft2() * L;
    const Eigen::Vector3d c = (p1 + p2) / 2, ax = (p2 - p1) / L;
    const Eigen::Matrix3d own =
        me * L * L / 12 * (Eigen::Matrix3d::Identity() - ax * ax.transpose()) +
        mat.rho_slug_per_ft3 * e.section.J_ft4() * L * ax * ax.transpose();
    m += me;
    first += me * c;
    I_o += own + me * skew(c).transpose() * skew(c);
  }
  const auto& p = mf.params;
  const double a = p.plate_length_x_ft, b = p.plate_width_y_ft;
  const double t = p.shuttle_mass_slug / (p.materials.at("steel").rho_slug_per_ft3 * a * b);
  const double ms = p.shuttle_mass_slug;
  const Eigen::Vector3d cp(0, 0, 0);
  m += ms;
  first += ms * cp;
  I_o += Eigen::Vector3d(ms * (b * b + t * t) / 12, ms * (a * a + t * t) / 12,
                         ms * (a * a + b * b) / 12)
             .asDiagonal()
             .toDenseMatrix() +
         ms * skew(cp).transpose() * skew(cp);
  for (const auto& pm : s.point_masses) {
    const Eigen::Vector3d c = s.nodes[pm.node].p_ft;
    m += pm.mass_slug;
    first += pm.mass_slug * c;
    I_o += pm.mass_slug * skew(c).transpose() * skew(c);
  }
  const Eigen::Vector3d cm = first / m;
  const Eigen::Matrix3d I_cm = I_o - m * skew(cm).transpose() * skew(cm);

  EXPECT_NEAR(mp.mass_slug, m, 1e-12 * m);
  EXPECT_LT((mp.cm_ft - cm).norm(), 1e-12);
  EXPECT_LT((mp.inertia_cm_slugft2 - I_cm).norm(), 1e-10 * I_cm.norm());
  // And the shuttle dominates: 13.85 of about 14.2 slug.
  EXPECT_GT(m, 13.85);
  EXPECT_LT(m, 15.0);
}

TEST(Model, LumpedNodeMassesAddUpToTheTotalAndDoNotChangeWithTheMesh) {
  scole::ModelFile mf = shipped();
  const scole::Structure coarse = scole::build_structure(mf.params);
  // With one element per member, every member's mass goes half to each end and nowhere else:
  // the translational lumped masses add up to the structure's mass (to rounding, 1e-12). (On a
  // finer mesh the joints keep these shares and the mesh nodes inside a member carry their
  // elements' on top: the joints' masses do not change with the mesh.)
  scole::ModelFile one = mf;
  one.params.mast_elements = 1;
  one.params.antenna_elements_per_tube = 1;
  const scole::Structure members = scole::build_structure(one.params);
  double total = 0;
  for (size_t i = 0; i < members.nodes.size(); ++i)
    total += scole::lumped_node_mass(members, static_cast<int>(i), 0);
  const auto mp = scole::mass_properties(scole::assemble(members));
  EXPECT_NEAR(total, mp.mass_slug, 1e-12 * mp.mass_slug);
  // At the joints (shuttle, mast tip, hub, rim vertices) the lumped mass is the same at four
  // times the elements and at one: what the laws give an actuator there does not depend on
  // the mesh.
  mf.params.mast_elements *= 4;
  mf.params.antenna_elements_per_tube *= 4;
  const scole::Structure fine = scole::build_structure(mf.params);
  for (const char* n : {"shuttle", "mast_tip", "hub", "antenna_tip", "rim_2"})
    for (int d = 0; d < 6; ++d)
      EXPECT_NEAR(scole::lumped_node_mass(fine, fine.node_index(n), d),
                  scole::lumped_node_mass(coarse, coarse.node_index(n), d), 1e-14)
          << n << " dir " << d;
  for (const char* n : {"shuttle", "mast_tip", "hub", "antenna_tip"})
    EXPECT_NEAR(scole::lumped_node_mass(members, members.node_index(n), 0),
                scole::lumped_node_mass(coarse, coarse.node_index(n), 0), 1e-14)
        << n;
  // The shuttle: its plate and half the mast; its rotations: the plate's inertia alone.
  const int sh = coarse.node_index("shuttle");
  EXPECT_GT(scole::lumped_node_mass(coarse, sh, 0), mf.params.shuttle_mass_slug);
  EXPECT_DOUBLE_EQ(scole::lumped_node_mass(coarse, sh, 3),
                   coarse.rigid_bodies[0].inertia_cm_slugft2(0, 0));
}

TEST(Model, MassAndStiffnessSymmetricStiffnessPsdWithSixDimensionalNullSpace) {
  const auto fe = scole::assemble(scole::build_structure(shipped().params));
  EXPECT_EQ((fe.M - fe.M.transpose()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((fe.K - fe.K.transpose()).cwiseAbs().maxCoeff(), 0.0);
  // Rigid-body motions are in the null space of K: |K R| relative to |K| at round-off.
  const Eigen::MatrixXd R = scole::rigid_body_modes(fe.structure);
  EXPECT_LT((fe.K * R).norm() / (fe.K.norm() * R.norm()), 1e-13);
  // Spectrum of K: exactly six eigenvalues at round-off level, the rest positive. The gap
  // between round-off (~1e-16 * max) and the smallest elastic stiffness is what is checked.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(fe.K);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double top = ev.cwiseAbs().maxCoeff();
  int zero = 0;
  for (int i = 0; i < ev.size(); ++i) {
    if (std::abs(ev(i)) < 1e-11 * top)
      ++zero;
    else
      EXPECT_GT(ev(i), 0.0) << "K has a negative eigenvalue " << ev(i);
  }
  EXPECT_EQ(zero, 6);
  // M is positive definite.
  Eigen::LLT<Eigen::MatrixXd> llt(fe.M);
  EXPECT_EQ(llt.info(), Eigen::Success);
}

TEST(Model, ModesAreMassOrthonormalAndDiagonalizeStiffness) {
  const auto fe = scole::assemble(scole::build_structure(shipped().params));
  const auto ma = scole::modal_analysis(fe);
  const Eigen::MatrixXd& X = ma.X;
  ASSERT_EQ(X.cols(), fe.dof());
  const Eigen::MatrixXd XtMX = X.transpose() * fe.M * X;
  EXPECT_LT((XtMX - Eigen::MatrixXd::Identity(X.cols(), X.cols())).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::MatrixXd XtKX = X.transpose() * fe.K * X;
  const double scale = ma.lambda.cwiseAbs().maxCoeff();
  Eigen::MatrixXd off = XtKX;
  off.diagonal().setZero();
  EXPECT_LT(off.cwiseAbs().maxCoeff(), 1e-9 * scale);
  // Each column solves K x = lambda M x: the residual is at the solver's round-off, which is
  // relative to the largest stiffness (|K| ~ 1e10 here), hence the 1e-12 * |K| |x| bound.
  for (int k = 6; k < 26; ++k) {
    const Eigen::VectorXd res = fe.K * X.col(k) - ma.lambda(k) * fe.M * X.col(k);
    EXPECT_LT(res.norm(), 1e-12 * fe.K.norm() * X.col(k).norm()) << "mode " << k;
  }
  // The rigid columns: three CM translations and three rotations about the principal axes.
  for (int k = 0; k < 6; ++k) EXPECT_LT(std::abs(XtKX(k, k)), 1e-9 * scale);
}

TEST(Model, CalibrationFromPerturbedStartReturnsToTable1) {
  scole::ModelFile mf = shipped();
  auto& p = mf.params;
  // Perturb every fitted parameter by 4 to 10 % (and the orientation by 3 deg).
  p.mast_section.outer_diameter_ft *= 1.06;
  p.mast_section.wall_ft *= 0.92;
  p.antenna_section.outer_diameter_ft *= 0.95;
  p.antenna_section.wall_ft *= 1.08;
  p.joint_mass_mast_tip_slug *= 1.10;
  p.joint_mass_hub_slug *= 0.90;
  p.plate_length_x_ft *= 0.96;
  p.plate_width_y_ft *= 1.05;
  p.orientation_deg += 3.0;
  const auto before = scole::elastic_frequencies_hz(p, 10);
  double err_before = 0;
  for (int i = 0; i < 10; ++i)
    err_before = std::max(err_before, std::abs(before[i] / scole::table1_hz()[i] - 1));
  ASSERT_GT(err_before, 0.02) << "the perturbation must move the frequencies";
  const scole::CalibrationResult r = scole::calibrate(mf);
  EXPECT_LT(r.max_abs_rel_err, 5e-3);
  EXPECT_LT(r.roll_time_s, 4.0);
  for (int i = 0; i < 10; ++i)
    EXPECT_NEAR(r.model_hz[i] / scole::table1_hz()[i], 1.0, 5e-3) << "mode " << i + 1;
  // The constraints hold: walls thinner than a quarter of the diameter, positive masses.
  const auto& q = r.model.params;
  EXPECT_LT(q.mast_section.wall_ft, q.mast_section.outer_diameter_ft / 4);
  EXPECT_LT(q.antenna_section.wall_ft, q.antenna_section.outer_diameter_ft / 4);
  EXPECT_GT(q.joint_mass_mast_tip_slug, 0);
  EXPECT_GT(q.joint_mass_hub_slug, 0);
  // The written model file reads back to the same frequencies.
  const scole::ModelFile back = scole::parse_model_text(scole::model_to_toml(r.model), "roundtrip");
  EXPECT_EQ(scole::elastic_frequencies_hz(back.params, 10), r.model_hz);
}

// ---- Bad input -------------------------------------------------------------------------------

std::string shipped_text() {
  std::ifstream in(kModel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Replace the first line that starts with `key =` by `key = value`, or delete it if value empty.
std::string with(const std::string& text, const std::string& key, const std::string& value) {
  std::regex re("(^|\\n)" + key + " = [^\\n]*");
  const std::string repl = value.empty() ? std::string("$1") : "$1" + key + " = " + value;
  std::string out = std::regex_replace(text, re, repl, std::regex_constants::format_first_only);
  EXPECT_NE(out, text) << "test setup: key " << key << " not found";
  return out;
}

void expect_error(const std::string& text, const std::string& must_contain) {
  try {
    scole::ModelFile m = scole::parse_model_text(text, "bad.toml");
    scole::build_structure(m.params);
    ADD_FAILURE() << "accepted a bad model; expected an error naming " << must_contain;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(must_contain), std::string::npos)
        << "message '" << e.what() << "' does not name " << must_contain;
  }
}

TEST(ModelInput, MissingKeyIsNamed) {
  expect_error(with(shipped_text(), "outer_diameter_ft", ""), "mast.outer_diameter_ft");
}
TEST(ModelInput, ZeroOrNegativeSizeIsNamed) {
  expect_error(with(shipped_text(), "plate_width_y_ft", "0.0"), "shuttle.plate_width_y_ft");
  expect_error(with(shipped_text(), "length_ft", "-10.0"), "mast.length_ft");
  expect_error(with(shipped_text(), "elements_per_tube", "0"), "antenna.elements_per_tube");
}
TEST(ModelInput, NanIsNamed) {
  expect_error(with(shipped_text(), "mass_slug", "nan"), "shuttle.mass_slug");
  expect_error(with(shipped_text(), "hub_mass_slug", "inf"), "joints.hub_mass_slug");
}
TEST(ModelInput, UnknownMaterialIsNamed) {
  expect_error(with(shipped_text(), "material", "\"unobtainium\""), "unobtainium");
}
TEST(ModelInput, WallThickerThanRadiusIsNamed) {
  expect_error(with(shipped_text(), "wall_ft", "1.0"), "mast.wall_ft");
}
TEST(ModelInput, UnknownKeyAndSyntaxErrorAreNamed) {
  expect_error(shipped_text() + "\n[mast2]\nx = 1\n", "mast2");
  expect_error(with(shipped_text(), "orientation_deg", "\"ninety\""), "antenna.orientation_deg");
  expect_error("[model\nname = 1", "line 1");
}
TEST(ModelInput, StructureThatFallsApartNamesTheNode) {
  const std::string loose = shipped_text() +
                            "\n[[extra_node]]\nname = \"sensor_box\"\nx_ft = 0.0\ny_ft = 5.0\n"
                            "z_ft = 0.0\n";
  expect_error(loose, "sensor_box");
  const std::string dangling = shipped_text() +
                               "\n[[extra_tube]]\nname = \"boom\"\nfrom = \"shuttle\"\n"
                               "to = \"nowhere\"\nmaterial = \"steel\"\nouter_diameter_ft = 0.1\n"
                               "wall_ft = 0.01\nelements = 2\n";
  expect_error(dangling, "boom");
}
TEST(ModelInput, ExtraTubeThatConnectsIsAccepted) {
  // The positive case of the same mechanism: a connected boom adds DOF and mass.
  const std::string boom = shipped_text() +
                           "\n[[extra_node]]\nname = \"boom_tip\"\nx_ft = 0.0\ny_ft = 5.0\n"
                           "z_ft = 0.0\n\n[[extra_tube]]\nname = \"boom\"\nfrom = \"shuttle\"\n"
                           "to = \"boom_tip\"\nmaterial = \"steel\"\nouter_diameter_ft = 0.1\n"
                           "wall_ft = 0.01\nelements = 2\n";
  const auto m = scole::parse_model_text(boom, "boom.toml");
  const auto s = scole::build_structure(m.params);
  EXPECT_EQ(s.dof(), scole::build_structure(shipped().params).dof() + 12);
}
TEST(ModelInput, MissingFileIsNamed) {
  try {
    scole::load_model_file("/nonexistent/model.toml");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/model.toml"), std::string::npos);
  }
}

}  // namespace

// The shipped models/scole.toml is fitted at a converged mesh: within 0.1 % of Table 1 there, its
// frequencies change by less than 1e-4 at twice the elements, and stay within 0.1 % at two and
// four times the elements (the sparse solver; it agrees with the dense one to 1e-9).
TEST(Model, ConvergedModelWithinTenthPercentAtItsMeshAndFiner) {
  const scole::ModelFile mf =
      scole::load_model_file(std::string(SCOLE_SOURCE_DIR) + "/models/scole.toml");
  const auto& t = scole::table1_hz();
  const std::vector<double> f0 = scole::elastic_frequencies_hz(mf.params, 10);
  for (int level : {1, 2, 4}) {
    scole::ScoleParams p = mf.params;
    p.mast_elements *= level;
    p.antenna_elements_per_tube *= level;
    const std::vector<double> f = scole::elastic_frequencies_hz(p, 10);
    for (size_t i = 0; i < t.size(); ++i) {
      EXPECT_LT(std::abs(f[i] / t[i] - 1), 1e-3) << "mode " << i + 1 << " at x" << level;
      EXPECT_LT(std::abs(f[i] / f0[i] - 1), 1e-4) << "mode " << i + 1 << " at x" << level;
    }
  }
}
