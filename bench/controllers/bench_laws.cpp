// Controller compute time per step for each law, 15 modes modeled, with the 10 and the 12
// actuator sets (and distributed sensing where the law needs it).
// Run: build/bin/bench_laws   (prints numbers; it never fails)
#include <benchmark/benchmark.h>

#include "run/inprocess.hpp"
#include "scenario/roster.hpp"
#include "scenario/scenario.hpp"
#include "scenario/setup.hpp"

namespace {

void Law(benchmark::State& state, const std::string& actuators, const std::string& sensors,
         const std::string& controller) {
  const std::string text =
      "[scenario]\nname = \"bench\"\ndt_s = 0.01\nduration_s = 1.0\n"
      "[plant]\nmodes = 15\n[actuators]\nset = \"" +
      actuators + "\"\n[sensors]\nset = \"" + sensors + "\"\n[controller]\n" + controller;
  const scole::Scenario sc =
      scole::parse_scenario(text, std::string(SCOLE_SOURCE_DIR) + "/scenarios/bench.toml");
  const scole::RunSetup s = scole::make_setup(sc);
  auto ctl = scole::make_controller(s.design, sc.controller);
  Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(s.sensors.size(), -1e-3, 1e-3);
  long long k = 0;
  for (auto _ : state) {
    Eigen::VectorXd f = ctl->command(k++, y);
    benchmark::DoNotOptimize(f.data());
  }
  state.counters["actuators"] = s.actuators.size();
  state.counters["sensor_channels"] = s.sensors.size();
}

const char* kUdc = "type = \"udc_decentralized\"\nR = 0.01\n";
const char* kUdcC = "type = \"udc\"\nR = 0.01\n";
const char* kNatProj = "type = \"natural\"\nR = 0.01\nestimation = \"pseudo_inverse\"\n";
const char* kNatDist = "type = \"natural\"\nR = 0.01\nestimation = \"modal_filter\"\n";
const char* kNatInv =
    "type = \"natural\"\nR = 0.01\nmodes_controlled = 8\nestimation = \"pseudo_inverse\"\n"
    "actuation = \"inversion\"\n";
const char* kPole =
    "type = \"pole_allocation\"\nalpha_per_s = -1.0\nestimation = \"pseudo_inverse\"\n";

struct LawCase {
  const char* name;
  const char* sensors;
  const char* controller;
};
const LawCase kLaws[] = {
    {"udc_decentralized", "collocated", kUdc},      {"udc_centralized", "collocated", kUdcC},
    {"natural_projected", "collocated", kNatProj},  {"natural_inverted", "collocated", kNatInv},
    {"natural_distsense", "distributed", kNatDist}, {"pole_allocation", "collocated", kPole}};

// Each law with the 10 and the 12 actuator sets, then natural control of every DOF.
const bool kRegistered = [] {
  for (const LawCase& l : kLaws)
    for (const std::string n : {"10", "12"})
      benchmark::RegisterBenchmark(("Law/" + std::string(l.name) + "_" + n).c_str(), Law,
                                   "scole" + n, std::string(l.sensors), std::string(l.controller));
  benchmark::RegisterBenchmark("Law/natural_distributed_all_dof", Law, std::string("distributed"),
                               std::string("distributed"), std::string(kNatDist));
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
