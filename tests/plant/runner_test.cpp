// Scenarios and the in-process runner: reproducibility, the maneuver, failures, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "nodes/plant/plant_node.hpp"
#include "run/inprocess.hpp"
#include "scenario/scenario.hpp"
#include "scenario/setup.hpp"

namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string scenario_text(const std::string& name) {
  return read(std::string(SCOLE_SOURCE_DIR) + "/scenarios/" + name + ".toml");
}

scole::Scenario parse(const std::string& text) {
  return scole::parse_scenario(text, std::string(SCOLE_SOURCE_DIR) + "/scenarios/test.toml");
}

std::string tmpdir(const std::string& name) {
  return std::string(::testing::TempDir()) + "scole_" + name + "_" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

TEST(Runner, SameScenarioTwiceGivesSameDigest) {
  const scole::RunSetup s = scole::make_setup(parse(scenario_text("fig5_roll30_none")));
  scole::RunOptions o;
  const auto a = scole::run_inprocess(s, o);
  const auto b =
      scole::run_inprocess(scole::make_setup(parse(scenario_text("fig5_roll30_none"))), o);
  EXPECT_EQ(a["digest"], b["digest"]);
  EXPECT_EQ(a["digest"].get<std::string>().size(), 64u);
  EXPECT_EQ(a["steps"], 1000);
  EXPECT_TRUE(a["failure"].is_null());
}

TEST(Runner, ContinuousBangBangTimeIsTwoSqrtThetaIOverM) {
  const scole::RunSetup s = scole::make_setup(parse(scenario_text("fig3c_roll180_m60")));
  const double I = s.ma.mass.inertia_cm_slugft2(0, 0);
  EXPECT_NEAR(s.command.duration(), 2 * std::sqrt(M_PI * I / 60.0), 1e-12);
  // The paper: a 180 deg roll at 60 ft-lb takes less than 4 s.
  EXPECT_LT(s.command.duration(), 4.0);
}

TEST(Runner, ShuttleTorqueManeuverExcitesTheAppendageDistributedDoesNot) {
  // Both with the exact (continuous-time) bang-bang: a moment at the shuttle, or Eq. (22).
  std::string text = scenario_text("fig3a_roll30_m20");
  text.replace(text.find("switching = \"discrete\""), 22, "switching = \"continuous\"");
  scole::RunOptions o;
  const auto shuttle = scole::run_inprocess(scole::make_setup(parse(text)), o);
  std::string dist = text;
  dist.replace(dist.find("realization = \"shuttle\""), 23, "realization = \"distributed\"");
  const auto distributed = scole::run_inprocess(scole::make_setup(parse(dist)), o);
  // Sec. IV: the Eq. (22) distribution excites no elastic mode; torques at the shuttle do.
  EXPECT_GT(shuttle["final_energy_elastic"].get<double>(), 1e-3);
  EXPECT_LT(distributed["final_energy_elastic"].get<double>(),
            1e-9 * shuttle["final_energy_elastic"].get<double>());
}

TEST(Runner, DiscreteSwitchingOvershootsTheTarget) {
  const scole::RunSetup s = scole::make_setup(parse(scenario_text("fig3a_roll30_m20")));
  // Fig. 3a: switched at samples the rotation overshoots 30 deg; continuous switching does not.
  EXPECT_GT(s.command.theta_end_rad(), M_PI / 6);
  EXPECT_LT(s.command.theta_end_rad(), M_PI / 6 * 1.1);
  EXPECT_DOUBLE_EQ(s.reference.theta_end_rad(), M_PI / 6);
}

// The plant's per-step check: a NaN or an infinity anywhere in x, x_dot or x_ddot, and an
// elastic displacement past the limit (a rigid-body motion alone is none), each named.
TEST(Runner, StateCheckFindsNonFiniteEntriesAndElasticDisplacement) {
  const scole::RunSetup s = scole::make_setup(parse(scenario_text("fig5_roll30_none")));
  const int n = s.fe.dof();
  scole::PlantOutput o;
  o.x = o.x_dot = o.x_ddot = Eigen::VectorXd::Zero(n);
  EXPECT_EQ(scole::check_state(s, o), "");
  for (Eigen::VectorXd scole::PlantOutput::*v :
       {&scole::PlantOutput::x, &scole::PlantOutput::x_dot, &scole::PlantOutput::x_ddot})
    for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity()})
      for (int i : {0, n / 2, n - 1}) {
        scole::PlantOutput b = o;
        (b.*v)(i) = bad;
        EXPECT_EQ(scole::check_state(s, b), "non-finite plant state") << i << " " << bad;
      }
  // A rigid translation of 5 ft in y0 of every node is no elastic displacement.
  scole::PlantOutput r = o;
  for (int i = 1; i < n; i += 6) r.x(i) = 5.0;
  EXPECT_EQ(scole::check_state(s, r), "");
  // One node's translation past the limit is.
  scole::PlantOutput e = o;
  e.x(n - 6 + 2) = 2.5 * s.sc.max_displacement_ft;
  EXPECT_NE(scole::check_state(s, e).find("elastic displacement"), std::string::npos);
}

TEST(Runner, BlowUpStopsWithStepAndCauseAndKeepsTheRecord) {
  std::string text = scenario_text("fig3c_roll180_m60");
  text += "\n[limits]\nmax_relative_rotation_rad = 0.02\n";
  const std::string dir = tmpdir("blowup");
  scole::RunOptions o;
  o.out_dir = dir;
  const auto j = scole::run_inprocess(scole::make_setup(parse(text)), o);
  ASSERT_FALSE(j["failure"].is_null());
  EXPECT_EQ(j["failure"]["component"], "plant");
  const long long step = j["failure"]["step"].get<long long>();
  EXPECT_GT(step, 0);
  EXPECT_LT(step, 800);
  EXPECT_NE(j["failure"]["cause"].get<std::string>().find("small-motion"), std::string::npos);
  // The record holds every step before the failure, and no NaN.
  const std::string csv = read(dir + "/record.csv");
  size_t lines = 0;
  for (char c : csv) lines += c == '\n';
  EXPECT_EQ(static_cast<long long>(lines), 1 + step);  // header + steps 0 .. step-1
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  EXPECT_EQ(csv.find("inf"), std::string::npos);
  const std::string summary = read(dir + "/summary.json");
  EXPECT_NE(summary.find("\"failure\""), std::string::npos);
}

// ---- Bad input: each error names the key. -----------------------------------------------

void expect_error(const std::string& text, const std::string& must_contain) {
  try {
    parse(text);
    ADD_FAILURE() << "accepted; expected an error naming " << must_contain;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(must_contain), std::string::npos) << e.what();
  }
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const size_t p = text.find(from);
  EXPECT_NE(p, std::string::npos) << "test setup: " << from;
  if (p != std::string::npos) text.replace(p, from.size(), to);
  return text;
}

TEST(ScenarioInput, UnknownNodeIsNamed) {
  expect_error(
      scenario_text("fig5_roll30_none") + "\n[[actuator]]\nnode = \"tail_fin\"\ndir = \"y\"\n",
      "tail_fin");
}
TEST(ScenarioInput, UnknownNodeErrorListsTheModelsNodes) {
  expect_error(
      scenario_text("fig5_roll30_none") + "\n[[actuator]]\nnode = \"tail_fin\"\ndir = \"y\"\n",
      "the model's nodes: shuttle,");
}

TEST(ScenarioInput, ActuatorModifiedByNameNeedsOnlyTheName) {
  // hub_y of scole10 with the limits of Sec. VII (0.15 lb): a failure given by name keeps
  // its node, direction and limit.
  const scole::Scenario sc = parse(scenario_text("fig10_roll30_udc10_saturated") +
                                   "\n[[actuator]]\nname = \"hub_y\"\nfailure = \"dead\"\n"
                                   "fail_step = 150\n");
  int found = 0;
  for (const auto& a : sc.actuators)
    if (a.name == "hub_y") {
      ++found;
      EXPECT_EQ(a.node, "hub");
      EXPECT_EQ(a.dir, 1);
      EXPECT_EQ(a.limit, 0.15);
      EXPECT_EQ(a.failure, scole::ActuatorSpec::Failure::Dead);
      EXPECT_EQ(a.fail_step, 150);
    }
  EXPECT_EQ(found, 1);
  EXPECT_EQ(sc.actuators.size(), 10u);
  // A new actuator still needs its node.
  expect_error(
      scenario_text("fig5_roll30_none") + "\n[[actuator]]\nname = \"extra\"\ndir = \"y\"\n",
      "node");
}
TEST(ScenarioInput, UnknownActuatorSetIsNamed) {
  expect_error(
      replace(scenario_text("fig5_roll30_none"), "set = \"shuttle6\"", "set = \"shuttle7\""),
      "shuttle7");
}
TEST(ScenarioInput, SensorOnAMissingDofIsNamed) {
  expect_error(scenario_text("fig5_roll30_none") +
                   "\n[[sensor]]\nnode = \"hub\"\ndir = \"w\"\nkind = \"velocity\"\n",
               "sensor[0].dir");
}
TEST(ScenarioInput, NonPositiveTimeStepIsNamed) {
  expect_error(replace(scenario_text("fig5_roll30_none"), "dt_s = 0.01", "dt_s = 0.0"),
               "scenario.dt_s");
  expect_error(replace(scenario_text("fig5_roll30_none"), "dt_s = 0.01", "dt_s = -0.01"),
               "scenario.dt_s");
}
TEST(ScenarioInput, NegativeToleranceIsNamed) {
  expect_error(replace(scenario_text("fig5_roll30_none"), "modes = 15", "modes = 15\nrtol = -1e-8"),
               "plant.rtol");
}
TEST(ScenarioInput, NanAnywhereIsNamed) {
  expect_error(replace(scenario_text("fig5_roll30_none"), "M_max_ftlb = 20.0", "M_max_ftlb = nan"),
               "maneuver.M_max_ftlb");
  expect_error(replace(scenario_text("fig5_roll30_none"), "duration_s = 10.0", "duration_s = nan"),
               "scenario.duration_s");
}
TEST(ScenarioInput, UnknownKeyAndModesBeyondTheModelAreNamed) {
  expect_error(replace(scenario_text("fig5_roll30_none"), "modes = 15", "modez = 15"),
               "plant.modez");
  expect_error(replace(scenario_text("fig5_roll30_none"), "modes = 15", "modes = 100000"),
               "plant.modes");
}
TEST(ScenarioInput, DesignModesBeyondThePlantsAreNamed) {
  const std::string t = scenario_text("fig6_roll30_udc10_truth30");
  expect_error(replace(t, "modes = 15", "modes = 31"), "design.modes");
  expect_error(replace(t, "modes = 15", "modes = 5"), "design.modes");
  expect_error(replace(t, "modes = 15", "mode = 15"), "design.mode");
}
// The plant integrates its 30 modes; the design model it publishes has the first 15 only, and
// they are the plant's own first 15 (same frequencies and mode rows).
TEST(ScenarioInput, DesignModelIsTheDesignNotTheTruth) {
  const scole::RunSetup rich = scole::make_setup(parse(scenario_text("fig6_roll30_udc10_truth30")));
  const scole::RunSetup same = scole::make_setup(parse(scenario_text("fig6_roll30_udc10")));
  EXPECT_EQ(rich.sc.plant.modes, 30);
  ASSERT_EQ(rich.design.omega_rad_s.size(), 15);
  EXPECT_EQ(rich.design.omega_rad_s, same.design.omega_rad_s);
  EXPECT_EQ(rich.design.X_actuator, same.design.X_actuator);
  EXPECT_EQ(rich.design.X_sensor.cols(), 15);
}
TEST(ScenarioInput, ShuttleSwitchingWithoutShuttleActuatorsIsRefused) {
  expect_error(replace(scenario_text("fig5_roll30_none"), "set = \"shuttle6\"", "set = \"none\""),
               "maneuver");
}
TEST(ScenarioInput, UnknownScenarioNameIsNamed) {
  try {
    scole::resolve_scenario("fig99_nothing");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fig99_nothing"), std::string::npos);
  }
}

}  // namespace

namespace {
bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}
}  // namespace

// The sensors, actuators and maneuver nodes build a Placement setup: every value it has must
// be the Full one bit for bit (they and the plant must agree to the last bit, or the digests of
// a distributed run leave the in-process one's), and it holds no modes.
TEST(Setup, PlacementHoldsFullsValuesBitForBitAndNoModes) {
  for (const char* name : {"fig6_roll30_udc10", "fig7_roll30_natural_distributed",
                           "claim_massdist_roll30_distributed_err10_none",
                           "fig12_roll180_udc12_pernode", "fig4a_impulse_r05"}) {
    SCOPED_TRACE(name);
    const scole::Scenario sc = parse(scenario_text(name));
    const scole::RunSetup f = scole::make_setup(sc);
    const scole::RunSetup p = scole::make_setup(sc, scole::SetupParts::Placement);
    EXPECT_EQ(f.parts, scole::SetupParts::Full);
    EXPECT_EQ(p.parts, scole::SetupParts::Placement);
    EXPECT_TRUE(same_bits(p.fe.M, f.fe.M));
    EXPECT_TRUE(same_bits(p.fe.K, f.fe.K));
    EXPECT_EQ(p.fe.dof(), f.fe.dof());
    EXPECT_TRUE(same_bits(p.ma.mass.inertia_cm_slugft2, f.ma.mass.inertia_cm_slugft2));
    EXPECT_TRUE(same_bits(p.ma.mass.cm_ft, f.ma.mass.cm_ft));
    EXPECT_EQ(std::memcmp(&p.ma.mass.mass_slug, &f.ma.mass.mass_slug, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&p.I_axis, &f.I_axis, sizeof(double)), 0);
    EXPECT_TRUE(same_bits(p.rt.Fa, f.rt.Fa));
    EXPECT_TRUE(same_bits(p.rt.Fcen, f.rt.Fcen));
    EXPECT_TRUE(same_bits(p.Fa_dist, f.Fa_dist));
    EXPECT_TRUE(same_bits(p.Fcen_dist, f.Fcen_dist));
    EXPECT_EQ(p.dof_actuator, f.dof_actuator);
    EXPECT_EQ(p.maneuver_actuators, f.maneuver_actuators);
    EXPECT_EQ(p.moment_node, f.moment_node);
    EXPECT_EQ(p.shuttle, f.shuttle);
    EXPECT_EQ(p.hub, f.hub);
    ASSERT_EQ(p.actuators.size(), f.actuators.size());
    for (size_t i = 0; i < p.actuators.size(); ++i) {
      EXPECT_EQ(p.actuators[i].node, f.actuators[i].node);
      EXPECT_EQ(p.actuators[i].dir, f.actuators[i].dir);
      EXPECT_EQ(p.actuators[i].name, f.actuators[i].name);
    }
    ASSERT_EQ(p.sensors.size(), f.sensors.size());
    for (size_t i = 0; i < p.sensors.size(); ++i) {
      EXPECT_EQ(p.sensors[i].node, f.sensors[i].node);
      EXPECT_EQ(p.sensors[i].dir, f.sensors[i].dir);
      EXPECT_EQ(p.sensors[i].kind, f.sensors[i].kind);
    }
    const double dt = sc.dt_s();
    for (long long k = 0; k < sc.steps; k += 7) {
      EXPECT_TRUE(same_bits(scole::maneuver_command(p, k), scole::maneuver_command(f, k))) << k;
      const double a = p.command.theta_dot(k * dt), b = f.command.theta_dot(k * dt);
      EXPECT_EQ(std::memcmp(&a, &b, sizeof(double)), 0) << k;
    }
    // What only the full setup has.
    EXPECT_EQ(p.ma.X.size(), 0);
    EXPECT_EQ(p.rt.G1.size(), 0);
    EXPECT_EQ(p.rt.Kc1.size(), 0);
    EXPECT_EQ(p.rt.M_translational.size(), 0);
    EXPECT_EQ(p.B.size(), 0);
    EXPECT_GT(f.ma.X.size(), 0);
    EXPECT_GT(f.rt.G1.size(), 0);
  }
}

TEST(Setup, ThePlantRefusesAPlacementSetup) {
  const scole::RunSetup p =
      scole::make_setup(parse(scenario_text("fig6_roll30_udc10")), scole::SetupParts::Placement);
  EXPECT_THROW(scole::make_plant(p), std::logic_error);
}
