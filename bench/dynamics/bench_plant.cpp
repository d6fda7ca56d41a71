// In-process plant speed: steps per second, CVODE right-hand-side evaluations per step, and how
// the cost and memory grow with the modes kept and, full order, with the mesh.
// Run: build/bin/bench_plant   (prints numbers; it never fails)
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdio>

#include "nodes/plant/plant_node.hpp"
#include "plant/scole_model.hpp"
#include "run/inprocess.hpp"
#include "scenario/scenario.hpp"
#include "scenario/setup.hpp"

namespace {

std::string scenario(const std::string& name) {
  return std::string(SCOLE_SOURCE_DIR) + "/scenarios/" + name + ".toml";
}

double matrix_bytes(const scole::Plant& p) {
  const double n = p.state_size() / 2.0;
  return 8.0 * (6 * n * n + 2 * p.dof() * p.n_modes());  // M^-1, K, G, Kc, Kns, B; X kept
}

// The whole 30 deg roll (fig5_roll30_none: 1000 steps of 10 ms), in process, no record.
void BM_Roll30InProcess(benchmark::State& state) {
  scole::Scenario sc = scole::load_scenario(scenario("fig5_roll30_none"));
  sc.plant.modes = static_cast<int>(state.range(0));
  const scole::RunSetup s = scole::make_setup(sc);
  long rhs = 0, steps = 0;
  for (auto _ : state) {
    const auto j = scole::run_inprocess(s, {});
    rhs += j["plant"]["rhs_evaluations"].get<long>();
    steps += j["steps"].get<long>();
  }
  const double sim_s = steps * sc.dt_s();
  state.counters["steps_per_s"] = benchmark::Counter(double(steps), benchmark::Counter::kIsRate);
  state.counters["x_realtime"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
  state.counters["rhs_per_step"] = double(rhs) / double(steps);
  state.counters["modes"] = sc.plant.modes;
  state.counters["elastic_modes"] = sc.plant.modes - 6;
}
// Modes kept, rigid-body modes included: 5, 9 (the default 15), 15 and 30 elastic modes.
BENCHMARK(BM_Roll30InProcess)->Arg(11)->Arg(15)->Arg(21)->Arg(36)->Unit(benchmark::kMillisecond);

// The same with exact stepping where no maneuver is under way (CVODE for the maneuver).
void BM_Roll30InProcessExactWhenConstant(benchmark::State& state) {
  scole::Scenario sc = scole::load_scenario(scenario("fig5_roll30_none"));
  sc.plant.modes = static_cast<int>(state.range(0));
  sc.plant.exact_when_constant = true;
  const scole::RunSetup s = scole::make_setup(sc);
  long steps = 0;
  for (auto _ : state) steps += scole::run_inprocess(s, {})["steps"].get<long>();
  state.counters["steps_per_s"] = benchmark::Counter(double(steps), benchmark::Counter::kIsRate);
  state.counters["x_realtime"] = benchmark::Counter(steps * sc.dt_s(), benchmark::Counter::kIsRate);
  state.counters["modes"] = sc.plant.modes;
}
BENCHMARK(BM_Roll30InProcessExactWhenConstant)
    ->Arg(11)
    ->Arg(15)
    ->Arg(21)
    ->Arg(36)
    ->Unit(benchmark::kMillisecond);

// The default scenario (UDC on 10 collocated pairs), in process, both integrators.
void BM_DefaultScenarioInProcess(benchmark::State& state) {
  scole::Scenario sc = scole::load_scenario(scenario("fig6_roll30_udc10"));
  sc.plant.exact_when_constant = state.range(0) != 0;
  const scole::RunSetup s = scole::make_setup(sc);
  long steps = 0;
  for (auto _ : state) steps += scole::run_inprocess(s, {})["steps"].get<long>();
  state.counters["steps_per_s"] = benchmark::Counter(double(steps), benchmark::Counter::kIsRate);
  state.counters["x_realtime"] = benchmark::Counter(steps * sc.dt_s(), benchmark::Counter::kIsRate);
  state.counters["exact_when_constant"] = state.range(0);
}
BENCHMARK(BM_DefaultScenarioInProcess)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The plant alone, during the maneuver (time-varying coefficients), per step of 10 ms.
void PlantSteps(benchmark::State& state, scole::Scenario sc) {
  const scole::RunSetup s = scole::make_setup(sc);
  auto plant = scole::make_plant(s);
  scole::ActuatorBank bank(s.actuators);
  long k = 0;
  const long rhs0 = plant->rhs_evaluations();
  for (auto _ : state) {
    const Eigen::VectorXd cmd = scole::maneuver_command(s, k);
    plant->advance(
        scole::with_disturbance(s, k, bank.step(k, scole::actuator_input(s, cmd), sc.dt_s())));
    benchmark::DoNotOptimize(plant->output().energy_total);
    ++k;
  }
  state.counters["steps_per_s"] = benchmark::Counter(double(k), benchmark::Counter::kIsRate);
  state.counters["rhs_per_step"] = double(plant->rhs_evaluations() - rhs0) / double(k);
  state.counters["dof"] = plant->dof();
  state.counters["states"] = plant->state_size();
  state.counters["matrix_MB"] = matrix_bytes(*plant) / 1e6;
}

void BM_PlantQuasiModal(benchmark::State& state) {
  scole::Scenario sc = scole::load_scenario(scenario("fig5_roll30_none"));
  sc.plant.modes = static_cast<int>(state.range(0));
  PlantSteps(state, sc);
}
BENCHMARK(BM_PlantQuasiModal)->Arg(11)->Arg(15)->Arg(21)->Arg(36)->Unit(benchmark::kMicrosecond);

// Full order on meshes of N elements per 2 ft antenna tube and 5 N on the 10 ft mast.
void BM_PlantFullOrderMesh(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  scole::ScoleParams p = scole::load_model_file(scole::default_model_path()).params;
  p.antenna_elements_per_tube = n;
  p.mast_elements = 5 * n;
  scole::ModelFile mf;
  mf.params = p;
  const std::string path = "/tmp/scole_bench_mesh_" + std::to_string(n) + ".toml";
  scole::save_model_file(mf, path);
  scole::Scenario sc = scole::load_scenario(scenario("fig5_roll30_none"));
  sc.model_path = path;
  sc.plant.order = scole::PlantOrder::Full;
  PlantSteps(state, sc);
  std::remove(path.c_str());
}
BENCHMARK(BM_PlantFullOrderMesh)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("peak resident memory of the benchmark process: %.1f MB\n", ru.ru_maxrss / 1024.0);
  return 0;
}
