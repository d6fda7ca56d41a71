// The controller roster in one process: which controllers drive at a step across swaps, the
// swaps it refuses and why, the scenario errors of the controller keys (each names its key),
// and in-process runs: per-node UDC equals whole UDC, a scheduled swap changes the record from
// its step on and not before.
#include "scenario/roster.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "run/inprocess.hpp"
#include "scenario/scenario.hpp"
#include "scenario/setup.hpp"

namespace {

using scole::ControllerInstance;
using scole::Roster;
using scole::Scenario;
using scole::SwapEntry;

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A shipped scenario's text up to its [controller] table: the plant, maneuver, actuators and
// sensors, without any controller.
std::string head_of(const std::string& name) {
  const std::string text = read_text(scole::resolve_scenario(name));
  const auto at = text.find("\n[controller]");
  if (at == std::string::npos) throw std::logic_error(name + ": no [controller] table");
  return text.substr(0, at + 1);
}

// `text` with its first `from` replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("no '" + from + "' in the text");
  return text.replace(at, from.size(), to);
}

Scenario parse(const std::string& text) { return scole::parse_scenario(text, "roster_test.toml"); }

// Natural control active, per-node UDC and a UDC over the two hub thrusters as standbys.
const char* kNaturalAndStandbys = R"(
[controller]
name = "natural"
type = "natural"
R = 0.01
q = 1.0
modes_controlled = 15
estimation = "modal_filter"
actuation = "projection"

[[controllers]]
name = "udc_nodes"
type = "udc_decentralized"
R = 0.01
per_node = true

[[controllers]]
name = "hubs"
type = "udc_decentralized"
R = 0.01
actuators = ["hub_x", "hub_y"]
)";

Scenario natural_and_standbys(const std::string& extra = "") {
  return parse(head_of("swap_roll30_natural_to_udc") + kNaturalAndStandbys + extra);
}

// What parse_scenario throws for `text` ("" if it does not).
std::string parse_error(const std::string& text) {
  try {
    parse(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string digest_of(Scenario sc, const std::string& out_dir = "") {
  const scole::RunSetup setup = scole::make_setup(sc);
  scole::RunOptions ro;
  ro.out_dir = out_dir;
  ro.record_dofs = false;
  const nlohmann::json j = scole::run_inprocess(setup, ro);
  EXPECT_TRUE(j["failure"].is_null()) << sc.name << ": " << j["failure"].dump();
  return j["digest"].get<std::string>();
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(f, l);) out.push_back(l);
  return out;
}

std::string tmp_dir(const std::string& name) {
  const std::string d = "/tmp/scole-roster-test-" + std::to_string(::getpid()) + "/" + name;
  std::filesystem::remove_all(d);
  return d;
}

const std::vector<std::string> kScole10 = {"shuttle_x",  "shuttle_y",  "shuttle_z",  "shuttle_rx",
                                           "shuttle_ry", "shuttle_rz", "mast_tip_x", "mast_tip_y",
                                           "hub_x",      "hub_y"};

}  // namespace

TEST(Roster, ControllersAndInstancesOfAScenario) {
  const Scenario sc = natural_and_standbys();
  ASSERT_EQ(sc.controllers.size(), 3u);
  EXPECT_EQ(sc.controllers[0].name, "natural");
  EXPECT_TRUE(sc.controllers[0].active);
  EXPECT_EQ(sc.controllers[0].actuators.size(), 10u);
  EXPECT_FALSE(sc.controllers[1].active);
  EXPECT_TRUE(sc.controllers[1].per_node);
  EXPECT_EQ(sc.controllers[1].actuators.size(), 10u);  // every actuator by default
  EXPECT_FALSE(sc.controllers[2].active);
  EXPECT_EQ(sc.controllers[2].actuators, (std::vector<int>{8, 9}));

  // One process per actuator, named <controller>.<actuator>, each driving its own actuator.
  const auto nodes = scole::instances_of(sc, 1);
  ASSERT_EQ(nodes.size(), 10u);
  for (size_t i = 0; i < nodes.size(); ++i) {
    EXPECT_EQ(nodes[i].name, "udc_nodes." + kScole10[i]);
    EXPECT_EQ(nodes[i].def, 1);
    EXPECT_TRUE(nodes[i].per_node);
    EXPECT_EQ(nodes[i].actuators, std::vector<int>{static_cast<int>(i)});
  }
  const auto whole = scole::instances_of(sc, 2);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].name, "hubs");
  EXPECT_FALSE(whole[0].per_node);
  EXPECT_EQ(scole::all_instances(sc).size(), 12u);
  EXPECT_EQ(scole::find_instance(sc, "udc_nodes.hub_x").actuators, std::vector<int>{8});
  EXPECT_THROW(scole::find_instance(sc, "udc_nodes.nowhere"), std::invalid_argument);

  // Only the active controller starts with the run; standbys wait for a live swap.
  EXPECT_EQ(scole::startup_defs(sc), std::vector<int>{0});
  // A scheduled swap's target, a shadow and the fallback start with it too.
  const Scenario sc2 = natural_and_standbys(R"(
[[swap]]
step = 300
to = "udc_nodes"
)");
  EXPECT_EQ(scole::startup_defs(sc2), (std::vector<int>{0, 1}));
  EXPECT_EQ(scole::startup_instances(sc2).size(), 11u);
  std::string shadow_text = kNaturalAndStandbys;
  shadow_text.replace(shadow_text.find("actuators = [\"hub_x\""), 0, "shadow = true\n");
  const Scenario sc3 = parse(head_of("swap_roll30_natural_to_udc") + shadow_text);
  EXPECT_TRUE(sc3.controllers[2].shadow);
  EXPECT_EQ(scole::startup_defs(sc3), (std::vector<int>{0, 2}));
  const Scenario sc4 = natural_and_standbys(R"(
[faults]
controller = "fallback"
fallback = "udc_nodes"
)");
  EXPECT_EQ(scole::startup_defs(sc4), (std::vector<int>{0, 1}));
}

TEST(Roster, ActiveDefsFollowTheSwaps) {
  const Scenario sc = natural_and_standbys(R"(
[[swap]]
step = 300
from = "natural"
to = "udc_nodes"

[[swap]]
step = 600
to = "natural"
)");
  const Roster r(sc);
  ASSERT_EQ(r.swaps().size(), 2u);
  EXPECT_EQ(r.swaps()[1].from, "udc_nodes");  // filled: the one driving natural's actuators
  EXPECT_EQ(r.swaps()[0].how, "scheduled");
  for (long long k : {0LL, 1LL, 299LL}) EXPECT_EQ(r.active_defs(k), std::vector<int>{0}) << k;
  for (long long k : {300LL, 301LL, 599LL}) EXPECT_EQ(r.active_defs(k), std::vector<int>{1}) << k;
  for (long long k : {600LL, 999LL}) EXPECT_EQ(r.active_defs(k), std::vector<int>{0}) << k;
  EXPECT_FALSE(r.active(2, 500));
  EXPECT_EQ(r.ever_active(), (std::vector<int>{0, 1}));

  const nlohmann::json j = scole::swaps_json(r.swaps());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0],
            (nlohmann::json{
                {"step", 300}, {"from", "natural"}, {"to", "udc_nodes"}, {"how", "scheduled"}}));

  // Without swaps the active controller drives throughout.
  const Scenario plain = natural_and_standbys();
  const Roster r0(plain);
  EXPECT_TRUE(r0.swaps().empty());
  EXPECT_EQ(r0.active_defs(0), std::vector<int>{0});
  EXPECT_EQ(r0.active_defs(plain.steps - 1), std::vector<int>{0});
  EXPECT_EQ(r0.ever_active(), std::vector<int>{0});
}

TEST(Roster, CheckRefusesWhatCannotHappen) {
  const Scenario sc = natural_and_standbys();
  ASSERT_EQ(sc.steps, 1000);
  Roster r(sc);
  auto why = [&](long long step, const std::string& from, const std::string& to) {
    SwapEntry e{step, from, to, "live"};
    return r.check(e);
  };
  auto has = [](const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
  };

  // Unknown controller: the reason names it and lists the scenario's.
  std::string w = why(100, "", "nosuch");
  EXPECT_TRUE(has(w, "unknown controller 'nosuch'")) << w;
  EXPECT_TRUE(has(w, "natural, udc_nodes, hubs")) << w;
  w = why(100, "nosuch", "udc_nodes");
  EXPECT_TRUE(has(w, "unknown controller 'nosuch'")) << w;

  // A controller over other actuators than the one it would replace.
  w = why(100, "", "hubs");
  EXPECT_TRUE(has(w, "no active controller drives exactly the actuators of 'hubs'")) << w;
  w = why(100, "natural", "hubs");
  EXPECT_TRUE(has(w, "'hubs' does not drive the same actuators as 'natural'")) << w;

  // Already active; `from` not active.
  w = why(100, "", "natural");
  EXPECT_TRUE(has(w, "'natural' is already active at step 100")) << w;
  w = why(100, "udc_nodes", "natural");
  EXPECT_TRUE(has(w, "already active")) << w;
  w = why(100, "hubs", "udc_nodes");
  EXPECT_TRUE(has(w, "'hubs' is not active at step 100")) << w;

  // Outside the run: step 0 (the initial roster) and from the run's last step + 1 on.
  for (long long k : {0LL, -5LL, 1000LL, 5000LL}) {
    w = why(k, "", "udc_nodes");
    EXPECT_TRUE(has(w, "is outside the run (1 to 999)")) << k << ": " << w;
  }
  EXPECT_EQ(why(1, "", "udc_nodes"), "");
  EXPECT_EQ(why(999, "", "udc_nodes"), "");

  // A good one: `from` is filled with the controller driving the same actuators.
  SwapEntry e{300, "", "udc_nodes", "live"};
  EXPECT_EQ(r.check(e), "");
  EXPECT_EQ(e.from, "natural");
  r.add(e);

  // Out of order: before the last swap.
  w = why(200, "udc_nodes", "natural");
  EXPECT_TRUE(has(w, "step 200 is before the last swap (step 300)")) << w;
  // After it, the roster is the new one: natural is a standby, udc_nodes drives.
  w = why(400, "", "udc_nodes");
  EXPECT_TRUE(has(w, "'udc_nodes' is already active at step 400")) << w;
  SwapEntry back{400, "", "natural", "live"};
  EXPECT_EQ(r.check(back), "");
  EXPECT_EQ(back.from, "udc_nodes");
}

TEST(Roster, SetTakesOnlyAConsistentExtension) {
  const Scenario sc = natural_and_standbys();
  Roster r(sc);
  r.set({300}, {"natural"}, {"udc_nodes"});
  ASSERT_EQ(r.swaps().size(), 1u);
  EXPECT_EQ(r.active_defs(300), std::vector<int>{1});
  r.set({300, 500}, {"natural", "udc_nodes"}, {"udc_nodes", "natural"});  // extends
  ASSERT_EQ(r.swaps().size(), 2u);
  EXPECT_EQ(r.active_defs(500), std::vector<int>{0});
  r.set({300, 500}, {"natural", "udc_nodes"}, {"udc_nodes", "natural"});  // the same again
  EXPECT_EQ(r.swaps().size(), 2u);
  EXPECT_THROW(r.set({300}, {"natural"}, {"udc_nodes"}), std::invalid_argument);  // shorter
  EXPECT_THROW(r.set({301, 500}, {"natural", "udc_nodes"}, {"udc_nodes", "natural"}),
               std::invalid_argument);  // changes a known swap
  EXPECT_THROW(r.set({300, 500, 600}, {"natural", "udc_nodes"}, {"udc_nodes", "natural", "x"}),
               std::invalid_argument);  // inconsistent lengths
  EXPECT_THROW(r.set({300, 500, 450}, {"natural", "udc_nodes", "natural"},
                     {"udc_nodes", "natural", "udc_nodes"}),
               std::invalid_argument);  // an added swap out of order
  EXPECT_THROW(
      r.set({300, 500, 700}, {"natural", "udc_nodes", "natural"}, {"udc_nodes", "natural", "hubs"}),
      std::invalid_argument);  // an added swap over other actuators
  EXPECT_EQ(r.swaps().size(), 2u);
}

TEST(Roster, ScenarioErrorsNameTheKey) {
  const std::string fig6 = head_of("fig6_roll30_udc10");
  struct Case {
    const char* what;
    std::string text;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"two active controllers on one actuator",
       fig6 + R"(
[controller]
type = "udc_decentralized"
R = 0.01
actuators = ["hub_x"]

[[controllers]]
name = "all"
type = "udc_decentralized"
R = 0.01
active = true
)",
       {"actuator 'hub_x' is driven by two active controllers, 'controller' and 'all'",
        "'active' or 'actuators'"}},
      {"unknown actuator in [[controllers]] actuators",
       fig6 + R"(
[controller]
type = "udc_decentralized"
R = 0.01

[[controllers]]
name = "b"
type = "udc_decentralized"
R = 0.01
actuators = ["hub_x", "nosuch"]
)",
       {"'controllers[0].actuators': unknown actuator \"nosuch\""}},
      {"unknown actuator in [controller] actuators",
       fig6 + R"(
[controller]
type = "udc_decentralized"
R = 0.01
actuators = ["nosuch"]
)",
       {"'controller.actuators': unknown actuator \"nosuch\""}},
      {"[[swap]] to an unknown controller",
       fig6 + R"(
[controller]
type = "udc_decentralized"
R = 0.01

[[swap]]
step = 100
to = "nosuch"
)",
       {"'swap[0]' (step 100", "unknown controller 'nosuch'"}},
      {"[[swap]] outside the run",
       fig6 + R"(
[controller]
type = "udc_decentralized"
R = 0.01

[[controllers]]
name = "b"
type = "udc_decentralized"
R = 0.02

[[swap]]
step = 1000
to = "b"
)",
       {"'swap[0].step' = 1000: expected 1 to 999"}},
      {"[[swap]] entries out of order",
       fig6 + R"(
[controller]
type = "udc_decentralized"
R = 0.01

[[controllers]]
name = "b"
type = "udc_decentralized"
R = 0.02

[[swap]]
step = 500
to = "b"

[[swap]]
step = 400
to = "controller"
)",
       {"'swap[1].step': swaps must be listed in step order"}},
      {"fallback not a standby",
       fig6 + R"(
[controller]
type = "udc_decentralized"
R = 0.01

[faults]
controller = "fallback"
fallback = "controller"
)",
       {"'faults.fallback' = \"controller\" is active from step 0, not a standby"}},
      {"fallback to an unknown controller",
       fig6 + R"(
[controller]
type = "udc_decentralized"
R = 0.01

[faults]
controller = "fallback"
fallback = "nosuch"
)",
       {"'faults.fallback' = \"nosuch\": no such controller"}},
      {"launch command without {exe}",
       fig6 + R"(
[controller]
type = "udc_decentralized"
R = 0.01

[[launch]]
components = ["controller"]
command = "ssh elsewhere {args}"
)",
       {"'launch[0].command' must contain {exe}"}},
      {"launch of an unknown component",
       fig6 + R"(
[controller]
type = "udc_decentralized"
R = 0.01

[[launch]]
components = ["nosuch"]
join = true
)",
       {"'launch[0].components': unknown component \"nosuch\""}},
      {"a law parameter of the wrong type",
       fig6 + "\n[controller]\ntype = \"udc_decentralized\"\nR = \"5\"\n",
       {"'controller.R' = \"5\": must be a number"}},
      {"a float for an integer law parameter",
       fig6 + "\n[controller]\ntype = \"natural\"\nmodes_controlled = 1.5\n",
       {"'controller.modes_controlled' = 1.5: must be an integer"}},
      {"an unknown key beside type = none",
       fig6 + "\n[controller]\ntype = \"none\"\nR = 0.01\n",
       {"unknown key 'controller.R' for type \"none\""}},
      {"a standby's parameter out of range",
       fig6 + "\n[controller]\ntype = \"udc_decentralized\"\nR = 0.01\n\n[[controllers]]\n"
              "name = \"b\"\ntype = \"udc_decentralized\"\nR = 0\n",
       {"'controllers[0].R' = 0: expected a number in (0, 1000000000000]"}},
      {"a standby's unknown key",
       fig6 + "\n[controller]\ntype = \"udc_decentralized\"\nR = 0.01\n\n[[controllers]]\n"
              "name = \"b\"\ntype = \"udc_decentralized\"\nR2 = 1\n",
       {"unknown key 'controllers[0].R2'"}},
      {"a 64-bit integer above its bound",
       replaced(fig6, "modes = 15", "modes = 4294967311") + "\n[controller]\ntype = \"none\"\n",
       {"'plant.modes' = 4294967311: expected an integer in [6, 100000]"}},
      {"an orbit radius with the gravity gradient off",
       replaced(fig6, "modes = 15", "modes = 15\norbit_radius_ft = \"far\"") +
           "\n[controller]\ntype = \"none\"\n",
       {"'plant.orbit_radius_ft' = \"far\": must be a number"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string e = parse_error(c.text);
    ASSERT_FALSE(e.empty()) << "accepted";
    EXPECT_EQ(e.rfind("roster_test.toml: ", 0), 0u) << e;
    for (const auto& part : c.expect) EXPECT_NE(e.find(part), std::string::npos) << e;
  }
  // The same texts without the fault parse.
  EXPECT_EQ(parse_error(fig6 + "\n[controller]\ntype = \"udc_decentralized\"\nR = 0.01\n"
                               "actuators = [\"hub_x\"]\n\n[[controllers]]\nname = \"all\"\n"
                               "type = \"udc_decentralized\"\nR = 0.01\nactive = true\n"
                               "actuators = [\"shuttle_x\", \"shuttle_y\", \"shuttle_z\", "
                               "\"shuttle_rx\", \"shuttle_ry\", \"shuttle_rz\", \"mast_tip_x\", "
                               "\"mast_tip_y\", \"hub_y\"]\n"),
            "");
  EXPECT_EQ(parse_error(fig6 + "\n[controller]\ntype = \"udc_decentralized\"\nR = 0.01\n\n"
                               "[[launch]]\ncomponents = [\"controller\"]\n"
                               "command = \"ssh elsewhere {exe} {args}\"\n"),
            "");
}

TEST(Roster, InprocessPerNodeEqualsWhole) {
  const Scenario whole = scole::load_scenario(scole::resolve_scenario("fig6_roll30_udc10"));
  const Scenario nodes = scole::load_scenario(scole::resolve_scenario("fig6_roll30_udc10_pernode"));
  ASSERT_EQ(nodes.controllers.size(), 1u);
  EXPECT_TRUE(nodes.controllers[0].per_node);
  EXPECT_EQ(scole::instances_of(nodes, 0).size(), 10u);
  const std::string a = digest_of(whole), b = digest_of(nodes);
  EXPECT_EQ(a.size(), 64u);
  EXPECT_EQ(a, b);
}

// A scheduled swap at S: record.csv row k holds the plant state at step k and the command of
// step k - 1, so rows 0..S equal the run without the swap and row S + 1 on differ.
void expect_swap_changes_record_from(const Scenario& with_swap, const std::string& name) {
  ASSERT_EQ(with_swap.swaps.size(), 1u);
  const long long S = with_swap.swaps[0].step;
  Scenario without = with_swap;
  without.swaps.clear();
  const std::string d1 = tmp_dir(name + "-swap"), d0 = tmp_dir(name + "-noswap");
  const std::string g1 = digest_of(with_swap, d1), g0 = digest_of(without, d0);
  EXPECT_NE(g1, g0);
  const auto r1 = lines_of(d1 + "/record.csv"), r0 = lines_of(d0 + "/record.csv");
  ASSERT_EQ(r1.size(), static_cast<size_t>(with_swap.steps + 2));  // header, steps 0..N
  ASSERT_EQ(r0.size(), r1.size());
  const size_t row_S = static_cast<size_t>(S) + 1;  // line of step S (after the header)
  for (size_t i = 0; i <= row_S; ++i) ASSERT_EQ(r1[i], r0[i]) << "line " << i << ", swap at " << S;
  size_t differ = 0;
  for (size_t i = row_S + 1; i < r1.size(); ++i) differ += r1[i] != r0[i];
  EXPECT_NE(r1[row_S + 1], r0[row_S + 1]) << "step " << S + 1 << " is unchanged by the swap";
  EXPECT_EQ(differ, r1.size() - row_S - 1) << "rows after the swap equal to the run without it";

  const auto j = nlohmann::json::parse(std::ifstream(d1 + "/summary.json"));
  ASSERT_EQ(j["swaps"].size(), 1u);
  EXPECT_EQ(j["swaps"][0]["step"], S);
  EXPECT_EQ(j["swaps"][0]["how"], "scheduled");
  EXPECT_TRUE(nlohmann::json::parse(std::ifstream(d0 + "/summary.json"))["swaps"].empty());
  if (!::testing::Test::HasFailure()) {
    std::error_code ec;
    std::filesystem::remove_all(d1, ec);
    std::filesystem::remove_all(d0, ec);
    std::filesystem::remove(std::filesystem::path(d1).parent_path(), ec);  // if empty
  }
}

TEST(Roster, ScheduledSwapChangesTheRunFromItsStepOnly) {
  // The shipped scenario (natural to per-node UDC at step 300).
  const Scenario shipped =
      scole::load_scenario(scole::resolve_scenario("swap_roll30_natural_then_udc_scheduled"));
  ASSERT_EQ(shipped.swaps.size(), 1u);
  EXPECT_EQ(shipped.swaps[0].step, 300);
  EXPECT_EQ(shipped.swaps[0].from, "natural");
  EXPECT_EQ(shipped.swaps[0].to, "udc_nodes");
  expect_swap_changes_record_from(shipped, "shipped");
  // A swap in the middle of the roll, on the live-swap scenario.
  const std::string text = read_text(scole::resolve_scenario("swap_roll30_natural_to_udc"));
  const Scenario mid =
      parse(text + "\n[[swap]]\nstep = 137\nfrom = \"natural\"\nto = \"udc_nodes\"\n");
  expect_swap_changes_record_from(mid, "mid-roll");
}
