// A kind of component added from outside the project's table: one row (add_component_kind) and
// a node class, run by the in-process conductor and by the distributed orchestrator over
// Cyclone DDS (its own process, scole-toy) with the project's kinds, without a line of the
// conductors naming it. The toy only reads: the run's digest is the run's without it.
//
// DDS domain 41 (the distributed run); the processes it starts are ended by the orchestrator
// by PID, and the test has a ctest timeout.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "nodes/components.hpp"
#include "run/distributed.hpp"
#include "run/inprocess.hpp"
#include "scenario/scenario.hpp"
#include "scenario/setup.hpp"
#include "tests/run/toy/toy_node.hpp"

namespace fs = std::filesystem;

namespace toy {

// The toy's row: after the project's kinds, on the chain, on Cyclone DDS under --dds mixed.
inline scole::ComponentKind toy_kind() {
  scole::ComponentKind k;
  k.name = "toy";
  k.make = [](const scole::NodeBuild& b) { return std::make_unique<ToyNode>(b.ctx); };
  return k;
}

}  // namespace toy

namespace {

constexpr long long kSteps = 150;
const std::string kScenario = std::string(SCOLE_SOURCE_DIR) + "/scenarios/fig6_roll30_udc10.toml";

scole::RunSetup setup() { return scole::make_setup(scole::load_for_run(kScenario, kSteps)); }

bool has_toy() {
  const auto names = scole::component_names();
  return std::find(names.begin(), names.end(), "toy") != names.end();
}

// The digest of the run without the toy, then with it: the same, and the toy computed
// every step in order.
TEST(ToyKind, RunsInProcessBesideTheProjectsKinds) {
  ASSERT_FALSE(has_toy());
  const auto plain = scole::run_inprocess(setup(), {});
  ASSERT_TRUE(plain["failure"].is_null()) << plain.dump();
  scole::add_component_kind(toy::toy_kind());
  ASSERT_TRUE(has_toy());
  toy::seen() = {};
  const auto with = scole::run_inprocess(setup(), {});
  ASSERT_TRUE(with["failure"].is_null()) << with.dump();
  EXPECT_EQ(with["digest"], plain["digest"]);
  EXPECT_EQ(toy::seen().steps, kSteps);
  EXPECT_EQ(toy::seen().last_step, kSteps - 1);
  EXPECT_TRUE(toy::seen().in_order);
  // A second row of the same name, a name that is not plain, a row without a factory.
  EXPECT_THROW(scole::add_component_kind(toy::toy_kind()), std::invalid_argument);
  scole::ComponentKind bad = toy::toy_kind();
  bad.name = "to y";
  EXPECT_THROW(scole::add_component_kind(bad), std::invalid_argument);
  bad.name = "toy2";
  bad.make = nullptr;
  EXPECT_THROW(scole::add_component_kind(bad), std::invalid_argument);
}

// A folder of its own with a bin/ of every kind's process: the project's, and scole-toy.
fs::path toy_dir() {
  if (!has_toy()) scole::add_component_kind(toy::toy_kind());
  const fs::path dir = fs::path(::testing::TempDir()) / ("scole_toy_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "bin");
  for (const auto& k : scole::component_names()) {
    const std::string exe = "scole-" + k;
    const fs::path from = k == "toy" ? fs::path(TOY_EXE) : fs::path(SCOLE_BIN_DIR) / exe;
    fs::create_symlink(from, dir / "bin" / exe);
  }
  return dir;
}

scole::distributed::Options toy_run(const fs::path& dir) {
  scole::distributed::Options o;
  o.scenario_path = kScenario;
  o.out_dir = (dir / "out").string();
  o.steps = kSteps;
  o.domain = 41;
  o.bin_dir = (dir / "bin").string();
  return o;
}

// The orchestrator launches scole-toy from the bin directory with the project's processes;
// the run's digest is the in-process one, and the toy's process saw every step.
TEST(ToyKind, RunsAsAProcessOverCyclone) {
  const fs::path dir = toy_dir();
  const auto plain = scole::run_inprocess(setup(), {});
  const std::string seen = (dir / "toy.txt").string();
  ::setenv("SCOLE_TOY_OUT", seen.c_str(), 1);
  const auto summary = scole::distributed::run_distributed(toy_run(dir));
  ::unsetenv("SCOLE_TOY_OUT");
  ASSERT_TRUE(summary["failure"].is_null()) << summary.dump(1);
  EXPECT_EQ(summary["digest"], plain["digest"]);
  bool toy_process = false;
  for (const auto& p : summary["processes"])
    toy_process = toy_process || p.value("component", "") == "toy";
  EXPECT_TRUE(toy_process) << summary["processes"].dump();
  std::ifstream in(seen);
  long long k = -1, lines = 0, expect = 0;
  double roll = 0;
  bool in_order = true;
  while (in >> k >> roll) {
    in_order = in_order && k == expect++;
    ++lines;
  }
  EXPECT_EQ(lines, kSteps);
  EXPECT_TRUE(in_order);
  fs::remove_all(dir);
}

// A toy that fails is named as the run's failure, at its step, with its cause, in process and
// over Cyclone DDS alike.
TEST(ToyKind, AFailingToyIsNamed) {
  const fs::path dir = toy_dir();
  ::setenv("SCOLE_TOY_FAIL_AT", "40", 1);
  const auto in = scole::run_inprocess(setup(), {});
  const auto over = scole::distributed::run_distributed(toy_run(dir));
  ::unsetenv("SCOLE_TOY_FAIL_AT");
  for (const auto* s : {&in, &over}) {
    ASSERT_FALSE((*s)["failure"].is_null()) << s->dump(1);
    EXPECT_EQ((*s)["failure"]["component"], "toy");
    EXPECT_EQ((*s)["failure"]["step"], 40);
    EXPECT_NE((*s)["failure"]["cause"].get<std::string>().find("on purpose"), std::string::npos)
        << (*s)["failure"].dump();
  }
  fs::remove_all(dir);
}

// A domain past the RTPS port mapping is refused before anything starts (the components
// would refuse it, each on its own).
TEST(ToyKind, DomainPastThePortMappingIsRefused) {
  scole::distributed::Options o;
  o.scenario_path = kScenario;
  o.steps = 5;
  o.domain = 231;
  o.bin_dir = SCOLE_BIN_DIR;
  try {
    scole::distributed::run_distributed(o);
    ADD_FAILURE() << "domain 231 was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--domain 231: expected 0..230");
  }
}

}  // namespace
