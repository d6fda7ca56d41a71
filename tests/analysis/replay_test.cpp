// scole replay: a run's controllers fed the record's measurements alone give the recorded
// commands bit for bit (CSV and HDF5, centralized, per node, across a scheduled swap, with a
// command delay), and its actuators fed the recorded commands the recorded forces; another
// controller (a standby of another gain) is reported at the first
// step and channel where its law, fed the same measurements directly, departs from the record.
#include "analysis/replay.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "analysis/report.hpp"
#include "record/record.hpp"
#include "run/inprocess.hpp"
#include "scenario/roster.hpp"
#include "scenario/scenario_edit.hpp"
#include "scenario/setup.hpp"

namespace fs = std::filesystem;
using namespace scole;

namespace {

std::string temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("scole-replay-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs the scenario text (written to DIR/scenario.toml) in process for `steps`, recorded in
// CSV and HDF5 (when built) into DIR/run; returns DIR/run.
std::string record_run(const std::string& name, const std::string& text, long long steps) {
  const std::string dir = temp_dir(name);
  const std::string path = dir + "/scenario.toml";
  std::ofstream(path) << text;
  Scenario sc = load_scenario(path);
  sc.steps = steps;
  RunOptions ro;
  ro.out_dir = dir + "/run";
  ro.record = hdf5_available() ? RecordFormat::Both : RecordFormat::Csv;
  ro.record_dofs = false;
  const nlohmann::json j = run_inprocess(make_setup(sc), ro);
  EXPECT_TRUE(j["failure"].is_null()) << j.dump();
  return ro.out_dir;
}

std::string scenario_text(const std::string& name) { return read_text(resolve_scenario(name)); }

void expect_identical(const std::string& run, long long steps, std::size_t channels,
                      const std::string& component = "controller") {
  for (const char* format : {"csv", "hdf5"}) {
    if (std::string(format) == "hdf5" && !hdf5_available()) continue;
    replay::Options o;
    o.record = run;
    o.format = format;
    o.component = component;
    const replay::Result r = replay::run(o);
    EXPECT_TRUE(r.identical) << format << ": " << r.json().dump();
    EXPECT_EQ(r.steps, steps) << format;
    EXPECT_EQ(r.channels, channels) << format;
    EXPECT_EQ(r.format, format);
  }
}

TEST(Replay, RecordedControllerIsIdentical) {
  const std::string run = record_run("fig6", scenario_text("fig6_roll30_udc10"), 150);
  expect_identical(run, 150, 10);
}

// The actuators alone, fed the recorded commands: the recorded forces, with saturation too.
TEST(Replay, ActuatorsAreIdentical) {
  const std::string run = record_run("act", scenario_text("fig6_roll30_udc10"), 120);
  expect_identical(run, 120, 10, "actuators");
  const std::string sat = record_run("act_sat", scenario_text("fig10_roll30_udc10_saturated"), 120);
  expect_identical(sat, 120, 10, "actuators");
  // A slower actuator (Eq. 27, a = -5 instead of -10) gives other forces from the same commands.
  replay::Options o;
  o.record = run;
  o.component = "actuators";
  o.set = {"actuators.a_per_s=-5.0"};
  const replay::Result r = replay::run(o);
  EXPECT_FALSE(r.identical);
  EXPECT_NE(r.key.find("force_"), std::string::npos) << r.key;
}

TEST(Replay, PerNodeControllersAreIdentical) {
  const std::string run = record_run("pernode", scenario_text("fig6_roll30_udc10_pernode"), 80);
  expect_identical(run, 80, 10);
}

// The controller that drives changes at step 300: each is replayed at the steps it drove.
TEST(Replay, ScheduledSwapIsIdentical) {
  const std::string run =
      record_run("swap", scenario_text("swap_roll30_natural_then_udc_scheduled"), 330);
  expect_identical(run, 330, 10);
  expect_identical(run, 330, 10, "actuators");
}

// A command given at step k acts from k + 2: the record holds the commands of steps 0..N-3.
TEST(Replay, CommandDelayIsIdentical) {
  const std::string text = set_scenario_key(scenario_text("fig6_roll30_udc10"),
                                            "scenario.command_delay_steps", "2", "test");
  const std::string run = record_run("delay", text, 100);
  expect_identical(run, 98, 10);
  expect_identical(run, 98, 10, "actuators");
}

// A standby of another gain: the replay's first difference is where its law, fed the recorded
// measurements directly (no node, no bus), first departs from the recorded commands, with the
// law's value there.
TEST(Replay, OtherGainDiffersWhereItsLawDeparts) {
  const std::string text = scenario_text("fig6_roll30_udc10") +
                           "\n[[controllers]]\nname = \"udc_soft\"\ntype = "
                           "\"udc_decentralized\"\nR = 0.05\n";
  const std::string run = record_run("gain", text, 150);
  expect_identical(run, 150, 10);  // the standby does not drive: the record is udc's

  replay::Options o;
  o.record = run;
  o.controller = "udc_soft";
  const replay::Result r = replay::run(o);
  ASSERT_FALSE(r.identical);
  EXPECT_EQ(r.controllers, std::vector<std::string>{"udc_soft"});

  const Scenario sc = load_scenario(fs::path(run).parent_path().string() + "/scenario.toml");
  const RunSetup s = make_setup(sc);
  const ControllerInstance inst = find_instance(sc, "udc_soft");
  InstanceLaw law = make_instance_law(s.design, sc, inst);
  const report::Table y = report::read_table(run + "/measurements.csv", true);
  const report::Table c = report::read_table(run + "/commands.csv", false);
  long long first = -1;
  size_t channel = 0;
  double value = 0;
  for (size_t k = 0; k < c.rows && first < 0; ++k) {
    Eigen::VectorXd yk(static_cast<Eigen::Index>(law.sensors.size()));
    for (Eigen::Index i = 0; i < yk.size(); ++i)
      yk(i) = y.cols[2 + static_cast<size_t>(law.sensors[static_cast<size_t>(i)])][k];
    const Eigen::VectorXd u = law.law->command(static_cast<long long>(k), yk);
    for (size_t a = 0; a < inst.actuators.size(); ++a) {
      const size_t col = 2 + static_cast<size_t>(inst.actuators[a]);
      if (u(static_cast<Eigen::Index>(a)) != c.cols[col][k]) {
        first = static_cast<long long>(k);
        channel = col;
        value = u(static_cast<Eigen::Index>(a));
        break;
      }
    }
  }
  ASSERT_GE(first, 0) << "R = 0.05 gave the commands of R = 0.01 at every step";
  EXPECT_EQ(r.step, first);
  EXPECT_NE(r.key.find(c.names[channel]), std::string::npos) << r.key << " vs " << c.names[channel];
  EXPECT_EQ(r.recorded, c.cols[channel][static_cast<size_t>(first)]);
  EXPECT_EQ(r.replayed, value);

  // The same gain change by editing the scenario: the recorded controller differs too.
  replay::Options e;
  e.record = run;
  e.set = {"controller.R=0.05"};
  EXPECT_FALSE(replay::run(e).identical);
}

TEST(Replay, BadInputNamesTheFileAndKey) {
  const std::string run = record_run("bad", scenario_text("fig6_roll30_udc10"), 30);
  auto message = [](replay::Options o) {
    try {
      replay::run(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  replay::Options o;
  o.record = run;
  o.component = "sensors";
  EXPECT_NE(message(o).find("--component sensors"), std::string::npos);
  o.component = "controller";
  o.controller = "nope";
  EXPECT_NE(message(o).find("--controller nope"), std::string::npos);
  o.controller.clear();
  // measurements.csv with a column less.
  {
    const report::Table t = report::read_table(run + "/measurements.csv", true);
    std::ofstream out(run + "/measurements.csv");
    for (size_t i = 0; i + 1 < t.names.size(); ++i) out << (i ? "," : "") << t.names[i];
    out << "\n";
    for (size_t r = 0; r < t.rows; ++r) {
      for (size_t i = 0; i + 1 < t.names.size(); ++i) out << (i ? "," : "") << t.cols[i][r];
      out << "\n";
    }
  }
  o.format = "csv";
  const std::string m = message(o);
  EXPECT_NE(m.find("measurements.csv"), std::string::npos) << m;
  EXPECT_NE(m.find("sensor channels"), std::string::npos) << m;
}

}  // namespace
