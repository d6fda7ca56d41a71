// Controller compute time per step for each law, 15 modes modeled, with the 10 and the 12
// actuator sets (and distributed sensing where the law needs it).
// Run: build/bin/bench_laws   (prints numbers; it never fails)
#include <benchmark/benchmark.h>

#include "scenario.hpp"
#include "inprocess.hpp"
#include "roster.hpp"
#include "setup.hpp"

namespace {

void Law(benchmark::State& state, const std::string& actuators, const std::string& sensors,
         const std::string& controller) {
  const std::string text = "[scenario]\nname = \"bench\"\ndt_s = 0.01\nduration_s = 1.0\n"
                           "[plant]\nmodes = 15\n[actuators]\nset = \"" + actuators +
                           "\"\n[sensors]\nset = \"" + sensors + "\"\n[controller]\n" + controller;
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
const char* kPole = "type = \"pole_allocation\"\nalpha_per_s = -1.0\nestimation = \"pseudo_inverse\"\n";

BENCHMARK_CAPTURE(Law, udc_decentralized_10, "scole10", "collocated", kUdc);
BENCHMARK_CAPTURE(Law, udc_decentralized_12, "scole12", "collocated", kUdc);
BENCHMARK_CAPTURE(Law, udc_centralized_10, "scole10", "collocated", kUdcC);
BENCHMARK_CAPTURE(Law, udc_centralized_12, "scole12", "collocated", kUdcC);
BENCHMARK_CAPTURE(Law, natural_projected_10, "scole10", "collocated", kNatProj);
BENCHMARK_CAPTURE(Law, natural_projected_12, "scole12", "collocated", kNatProj);
BENCHMARK_CAPTURE(Law, natural_inverted_10, "scole10", "collocated", kNatInv);
BENCHMARK_CAPTURE(Law, natural_inverted_12, "scole12", "collocated", kNatInv);
BENCHMARK_CAPTURE(Law, natural_distsense_10, "scole10", "distributed", kNatDist);
BENCHMARK_CAPTURE(Law, natural_distsense_12, "scole12", "distributed", kNatDist);
BENCHMARK_CAPTURE(Law, pole_allocation_10, "scole10", "collocated", kPole);
BENCHMARK_CAPTURE(Law, pole_allocation_12, "scole12", "collocated", kPole);
BENCHMARK_CAPTURE(Law, natural_distributed_all_dof, "distributed", "distributed", kNatDist);

}  // namespace

BENCHMARK_MAIN();
