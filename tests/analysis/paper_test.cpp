// The control laws in closed loop with the plant, and the paper's qualitative findings of
// Sec. VII, each checked from the runs' summaries. Where the calibrated model disagrees with
// the paper, the test asserts the measured outcome and says so.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "analysis/report.hpp"
#include "controllers/laws.hpp"
#include "nodes/actuators/actuators_node.hpp"
#include "nodes/plant/plant_node.hpp"
#include "nodes/sensors/sensors_node.hpp"
#include "run/inprocess.hpp"
#include "scenario/roster.hpp"
#include "scenario/scenario.hpp"
#include "scenario/setup.hpp"

namespace {

nlohmann::json run(const std::string& name, const std::string& edit_from = "",
                   const std::string& edit_to = "") {
  static std::map<std::string, nlohmann::json> cache;
  const std::string key = name + "|" + edit_from + "|" + edit_to;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  std::string path = std::string(SCOLE_SOURCE_DIR) + "/scenarios/" + name + ".toml";
  scole::Scenario sc = scole::load_scenario(path);
  if (!edit_from.empty()) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const size_t p = text.find(edit_from);
    EXPECT_NE(p, std::string::npos) << edit_from;
    text.replace(p, edit_from.size(), edit_to);
    sc = scole::parse_scenario(text, path);
  }
  const auto j = scole::run_inprocess(scole::make_setup(sc), {});
  EXPECT_TRUE(j["failure"].is_null()) << name << ": " << j["failure"].dump();
  cache[key] = j;
  return j;
}

double E(const nlohmann::json& j, const char* k) { return j[k].get<double>(); }

TEST(Paper, FullOrderAgreesWithQuasiModalOnAShortCase) {
  // The 30 deg roll under UDC, its first second (the acceleration and part of the
  // deceleration), quasi-modal with 15 modes and at full order (every DOF, every mode).
  std::ostringstream log;
  const std::string out = ::testing::TempDir() + "/scole_full_order_check";
  const scole::report::OrderComparison c =
      scole::report::compare_orders("fig6_roll30_udc10", out, log, 100);
  EXPECT_EQ(c.modes, 15);
  EXPECT_GT(c.dof, c.modes);
  ASSERT_GT(c.quasi.peak_energy, 0);
  // Both see the same maneuver: the energy is the rigid-body perturbation and the first
  // elastic modes, which the 15 modes hold to the truncation's share (the higher modes take
  // under 1 % of Eq. 22's load on the shuttle-torque realization).
  EXPECT_LT(c.max_rel_diff, 1e-2) << log.str();  // measured 1.3e-3 over the whole 10 s run
  EXPECT_GT(c.full_steps_per_s, 0);
}

TEST(Paper, EveryControlled30DegreeCaseEndsBelowTheUncontrolledOne) {
  const double none = E(run("fig5_roll30_none"), "final_energy");
  for (const char* s :
       {"fig6_roll30_udc10", "fig7_roll30_natural_distributed", "fig7_roll30_projact_distsense",
        "fig7_roll30_projected_collocated", "fig10_roll30_udc10_saturated"})
    EXPECT_LT(E(run(s), "final_energy"), 1e-2 * none) << s;
}

TEST(Paper, DistributedNaturalControlHasTheLeastEnergy) {
  const auto best = run("fig7_roll30_natural_distributed");
  for (const char* s :
       {"fig6_roll30_udc10", "fig7_roll30_projact_distsense", "fig7_roll30_projected_collocated"}) {
    EXPECT_LT(E(best, "final_energy"), E(run(s), "final_energy")) << s;
    EXPECT_LT(E(best, "peak_energy"), E(run(s), "peak_energy")) << s;
    EXPECT_LT(E(best, "energy_integral"), E(run(s), "energy_integral")) << s;
  }
}

TEST(Paper, UdcOnTenCollocatedPairsBeatsProjectedSensingAndActuating) {
  const auto udc = run("fig6_roll30_udc10"), proj = run("fig7_roll30_projected_collocated");
  EXPECT_LT(E(udc, "final_energy"), E(proj, "final_energy"));
  EXPECT_LT(E(udc, "peak_energy"), E(proj, "peak_energy"));
  EXPECT_LT(E(udc, "energy_integral"), E(proj, "energy_integral"));
}

TEST(Paper, SaturationRaisesEnergyAndEffort) {
  const auto free = run("fig6_roll30_udc10"), sat = run("fig10_roll30_udc10_saturated");
  EXPECT_GT(E(sat, "peak_energy"), E(free, "peak_energy"));
  EXPECT_GT(E(sat, "energy_integral"), E(free, "energy_integral"));
  EXPECT_GT(E(sat, "effort"), E(free, "effort"));
}

TEST(Paper, TwoMoreActuatorsIn180DegreeRoll) {
  const auto u10 = run("fig12_roll180_udc10"), u12 = run("fig12_roll180_udc12");
  // The paper: about 50 % less effort. Measured on the calibrated model: the effort is the
  // same to a few per cent (1.03 with the lumped actuator masses; it is spent on the shuttle's
  // rigid-body correction, which the two thrusters do not change) while the residual energy
  // drops by more than 10 times.
  EXPECT_NEAR(E(u12, "effort") / E(u10, "effort"), 1.0, 0.05);
  EXPECT_LT(E(u12, "final_energy"), 0.1 * E(u10, "final_energy"));
  EXPECT_LE(E(u12, "energy_integral"), E(u10, "energy_integral"));
  // Distributed natural control remains the best case over the run (energy integral and
  // peak); at the end UDC 12 is below it (3e-8 against 8e-7 ft lbf, measured).
  const auto nat = run("fig12_roll180_natural_distributed");
  EXPECT_LT(E(nat, "energy_integral"), E(u12, "energy_integral"));
  EXPECT_LT(E(nat, "peak_energy"), E(u12, "peak_energy"));
}

TEST(Paper, ActuatorDynamicsInTheLawLowersEnergyAndEffort) {
  // Fig. 4: the impulse response under natural control designed with and without actuator
  // dynamics, for several actuator decay rates a (b = -a, unit gain).
  double last_gap = 1e300;
  for (int a : {-2, -5, -10, -30}) {
    const std::string A = std::to_string(a) + ".0", B = std::to_string(-a) + ".0";
    const std::string from = "a_per_s = -10.0\nb = 10.0";
    const std::string to = "a_per_s = " + A + "\nb = " + B;
    const auto with = run("fig4a_impulse_r05", from, to);
    std::string s = "fig4a_impulse_r05";
    const auto without =
        run(s, from + "\n", to + "\n");  // the same actuator, then the classical law below
    scole::Scenario sc =
        scole::load_scenario(std::string(SCOLE_SOURCE_DIR) + "/scenarios/" + s + ".toml");
    sc.act_a_per_s = a;
    sc.act_b = -a;
    sc.controller.numbers["actuator_dynamics"] = 0;
    const auto classical = scole::run_inprocess(scole::make_setup(sc), {});
    EXPECT_LT(E(with, "energy_integral"), E(classical, "energy_integral")) << "a = " << a;
    EXPECT_LT(E(with, "effort"), E(classical, "effort")) << "a = " << a;
    EXPECT_EQ(with["digest"], without["digest"]);
    // As a -> -inf the difference vanishes.
    const double gap = E(classical, "energy_integral") / E(with, "energy_integral") - 1;
    EXPECT_LT(gap, last_gap) << "a = " << a;
    last_gap = gap;
  }
  EXPECT_LT(last_gap, 0.05);
}

TEST(Paper, ActuatorDynamicsDelaysTheManeuverInProportionToTheMeanRateOverA) {
  // Sec. VII after Fig. 4: the maneuver's moment through the shuttle's actuators switched at
  // samples, through Eq. 27 (a = -10) and ideally. A first-order lag 1/|a| behind a rate
  // theta_dot leaves the attitude theta_dot / |a| behind, largest at the switch, where the rate
  // is twice the mean: the lag's attitude error is about 2 x (mean rate / |a|).
  std::vector<double> ratio, lag_error;
  for (const char* name : {"fig3a_roll30_m20", "fig3b_roll180_m20", "fig3c_roll180_m60"}) {
    double peak[2] = {0, 0};
    scole::Scenario sc =
        scole::load_scenario(std::string(SCOLE_SOURCE_DIR) + "/scenarios/" + name + ".toml");
    sc.maneuver.discrete_switching = true;
    double mean_rate = 0;
    for (int ideal = 0; ideal < 2; ++ideal) {
      sc.act_dynamics = ideal == 0;
      scole::RunOptions o;
      o.out_dir = ::testing::TempDir() + "/scole_lag_" + name + std::to_string(ideal);
      o.record_dofs = false;
      const auto j = scole::run_inprocess(scole::make_setup(sc), o);
      ASSERT_TRUE(j["failure"].is_null()) << name;
      mean_rate = sc.maneuver.angle_rad / E(j, "maneuver_s");
      peak[ideal] = scole::report::peak_rigid_roll_error(scole::report::Run(o.out_dir));
    }
    ratio.push_back(mean_rate / std::abs(sc.act_a_per_s));
    lag_error.push_back(peak[0] - peak[1]);
    // Within 25 % of 2 x mean rate / |a| (the rate is not constant over the lag's 0.1 s, and
    // the ideal run's own sampling error is subtracted).
    EXPECT_NEAR(lag_error.back() / ratio.back(), 2.0, 0.5) << name;
  }
  // Ordered as the ratio (3a, then 3b at 20 ft-lb, then 3c at 60 ft-lb).
  for (size_t i = 0; i < 3; ++i)
    for (size_t k = 0; k < 3; ++k)
      if (ratio[i] < ratio[k]) {
        EXPECT_LT(lag_error[i], lag_error[k]) << i << " " << k;
      }
}

TEST(Paper, MassMatrixManeuverDistributionExcitesLittleElasticMotionEvenWithAWrongMass) {
  // Sec. VIII: the Eq. 22 loads are M times the rigid rotation's acceleration field, so the
  // exact distribution leaves the elastic modes alone up to the centrifugal part's sampling;
  // a mass error e adds loads of order e, whose elastic energy grows as e^2. Measured on the
  // 30 deg roll without vibration control (peak elastic energy, ft lbf).
  const double shuttle = E(run("fig5_roll30_none"), "peak_energy_elastic");
  const double exact = E(run("claim_massdist_roll30_distributed_none"), "peak_energy_elastic");
  const double err10 =
      E(run("claim_massdist_roll30_distributed_err10_none"), "peak_energy_elastic");
  EXPECT_LT(exact, err10);
  EXPECT_LT(err10, shuttle);
  // Doubling the error: the forced part of the response doubles, its energy grows by 2^2
  // (the exact distribution's own share is small beside it); 3-5 allows for the interference
  // of the two.
  const double err20 = E(run("claim_massdist_roll30_distributed_err10_none",
                             "distribution_mass_error = 0.1", "distribution_mass_error = 0.2"),
                         "peak_energy_elastic");
  EXPECT_GT(err20 / err10, 3.0);
  EXPECT_LT(err20 / err10, 5.0);
}

TEST(Paper, TheManeuverMomentExcitesLeastAtTheShuttle) {
  // Sec. VIII: the points of maximum mass are the best actuator locations for the maneuver.
  const auto shuttle = run("fig5_roll30_none");
  for (const char* s :
       {"claim_placement_roll30_moment_mast_tip_none", "claim_placement_roll30_moment_hub_none"}) {
    const auto j = run(s);
    EXPECT_LT(E(shuttle, "peak_energy_elastic"), E(j, "peak_energy_elastic")) << s;
    EXPECT_LT(E(shuttle, "final_energy_elastic"), E(j, "final_energy_elastic")) << s;
  }
}

TEST(Paper, UdcThrustersAtTheMastTipAndHubLeaveTheLeastEnergy) {
  // Sec. VIII: the points of maximum mass are the best actuator locations for the vibration
  // control (UDC's force at a pair is its mass times the feedback, Eq. 64).
  const auto best = run("fig6_roll30_udc10");
  for (const char* s : {"claim_placement_roll30_udc10_rim24", "claim_placement_roll30_udc10_tip"}) {
    const auto j = run(s);
    EXPECT_LT(E(best, "final_energy"), E(j, "final_energy")) << s;
    EXPECT_LT(E(best, "energy_integral"), E(j, "energy_integral")) << s;
  }
}

// ---- The laws in closed loop ---------------------------------------------------------------

TEST(ClosedLoop, UdcGivesEveryModeTheDecayRateAlpha) {
  // Free decay from an initial deformation under centralized UDC (Eq. 60, 62) with an
  // actuator and sensors at every DOF: each mode's amplitude decays as e^{alpha t}. A short
  // sample period (1 ms) keeps the sampled loop close to the continuous design.
  std::string text =
      "[scenario]\nname = \"udc_decay\"\ndt_s = 0.001\nduration_s = 1.5\n"
      "[plant]\nmodes = 12\n"
      "[actuators]\nset = \"distributed\"\na_per_s = -40.0\nb = 40.0\n"
      "[sensors]\nset = \"distributed\"\n"
      "[controller]\ntype = \"udc\"\nalpha_per_s = -2.0\n";
  scole::Scenario sc =
      scole::parse_scenario(text, std::string(SCOLE_SOURCE_DIR) + "/scenarios/x.toml");
  scole::RunSetup s = scole::make_setup(sc);
  auto plant = scole::make_plant(s);
  scole::Plant& p = *plant;
  // Start the structure in its first six elastic modes.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(s.fe.dof());
  for (int r = 6; r < 12; ++r) x += 1e-3 * s.ma.X.col(r);
  p.set_state(x, Eigen::VectorXd::Zero(s.fe.dof()));
  scole::SensorComponent sensors(s);
  scole::ActuatorComponent actuators(s);
  auto ctl = scole::make_controller(s.design, sc.controller);
  std::vector<Eigen::VectorXd> E;
  scole::PlantOutput o = p.output();
  for (long long k = 0; k < sc.steps; ++k) {
    const auto a =
        actuators.step(k, scole::maneuver_command(s, k), ctl->command(k, sensors.measure(k, o)));
    p.advance(a.profile);
    o = p.output();
    E.push_back(o.energy_mode);
  }
  // Modal energy of an oscillation decaying as e^{alpha t} falls as e^{2 alpha t}: fit the
  // slope of log E between 0.5 s and 1.5 s (after the actuator transient, |a| = 40 /s).
  for (int r = 6; r < 12; ++r) {
    const double e0 = E[499](r), e1 = E[1499](r);
    const double rate = std::log(e1 / e0) / (2 * 1.0);
    // Energy of one mode oscillates at 2 w_r between kinetic and potential; the total modal
    // energy ripples by O(alpha / w_r); 10 % covers it for w_r >= 2 pi * 1 Hz.
    EXPECT_NEAR(rate / -2.0, 1.0, 0.10) << "mode " << r + 1 << " rate " << rate;
  }
}

TEST(ClosedLoop, DecentralizedEqualsCentralizedWithDiagonalMass) {
  // The shuttle's three force actuators: the mass block at their DOF is diagonal (a tube along
  // z0 couples the node's translations only with its rotations), so Eq. 64 and Eq. 60
  // coincide.
  std::string base =
      "[scenario]\nname = \"d\"\ndt_s = 0.01\nduration_s = 2.0\n"
      "[maneuver]\nangle_deg = 10.0\nM_max_ftlb = 20.0\nswitching = \"continuous\"\n"
      "[actuators]\nset = \"none\"\n[sensors]\nset = \"collocated\"\n"
      "[[actuator]]\nnode = \"shuttle\"\ndir = \"x\"\n"
      "[[actuator]]\nnode = \"shuttle\"\ndir = \"y\"\n"
      "[[actuator]]\nnode = \"shuttle\"\ndir = \"z\"\n";
  const std::string path = std::string(SCOLE_SOURCE_DIR) + "/scenarios/x.toml";
  scole::Scenario a =
      scole::parse_scenario(base + "[controller]\ntype = \"udc\"\nR = 0.01\n", path);
  scole::Scenario b =
      scole::parse_scenario(base + "[controller]\ntype = \"udc_decentralized\"\nR = 0.01\n", path);
  const scole::RunSetup sa = scole::make_setup(a);
  Eigen::MatrixXd off = sa.design.M_actuator;
  off.diagonal().setZero();
  ASSERT_EQ(off.cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(sa.design.M_actuator.rows(), 3);
  const auto ja = scole::run_inprocess(sa, {});
  const auto jb = scole::run_inprocess(scole::make_setup(b), {});
  // The same products of the same doubles in both laws: the runs are identical.
  EXPECT_GT(E(ja, "effort"), 0.0);
  EXPECT_EQ(ja["digest"], jb["digest"]);
}

// ---- Bad input -----------------------------------------------------------------------------

void expect_error(
    const std::string& controller, const std::string& must_contain,
    const std::string& sets = "[actuators]\nset = \"scole10\"\n[sensors]\nset = \"collocated\"\n") {
  const std::string text = "[scenario]\nname = \"bad\"\ndt_s = 0.01\nduration_s = 1.0\n" + sets +
                           "[controller]\n" + controller;
  try {
    scole::Scenario sc =
        scole::parse_scenario(text, std::string(SCOLE_SOURCE_DIR) + "/scenarios/x.toml");
    const scole::RunSetup s = scole::make_setup(sc);
    scole::make_controller(s.design, sc.controller);
    ADD_FAILURE() << "accepted; expected an error naming " << must_contain;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(must_contain), std::string::npos) << e.what();
  }
}

TEST(ControllerInput, BadParametersAreNamed) {
  expect_error("type = \"natural\"\nR = 0.0\n", "R");
  expect_error("type = \"natural\"\nR = -1.0\n", "R");
  expect_error("type = \"natural\"\nmodes_controlled = 40\n", "modes_controlled");
  expect_error("type = \"pole_allocation\"\nalpha_per_s = 0.5\n", "alpha");
  expect_error("type = \"udc_decentralized\"\nalpha_per_s = 1.0\n", "alpha_per_s");
  expect_error("type = \"natural\"\nR = 0.01\nestimation = \"guess\"\n", "estimation");
  expect_error("type = \"natural\"\nRr = 0.01\n", "controller.Rr");
  expect_error("type = \"lqg\"\n", "lqg");
}

TEST(ControllerInput, InversionThatTheActuatorsCannotRealizeIsRefused) {
  // 15 modes cannot be inverted with 10 actuators.
  expect_error("type = \"natural\"\nR = 0.01\nmodes_controlled = 15\nactuation = \"inversion\"\n",
               "mode");
}

TEST(ControllerInput, UdcWithoutCollocatedSensorsIsRefused) {
  expect_error("type = \"udc_decentralized\"\nR = 0.01\n", "collocated",
               "[actuators]\nset = \"scole10\"\n[sensors]\nset = \"none\"\n");
}

}  // namespace
