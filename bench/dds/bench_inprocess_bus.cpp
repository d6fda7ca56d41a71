// The in-process bus's hot path: write one PlantStateSample-size sample (477 doubles, the
// plant's state of the default scenario) and take it back, and a take that polls an empty
// queue (the lockstep polls with a zero timeout).
#include <benchmark/benchmark.h>

#include <chrono>
#include <vector>

#include "common/dds/transport.hpp"

namespace {

using scole::dds::PlantStateSample;

constexpr std::size_t kDoubles = 477;

PlantStateSample plant_state() {
  PlantStateSample s;
  s.run_id = "bench";
  // 477 doubles in all: 3 x 150 node DOF vectors, 2 x 12 modal vectors, 3 energies.
  s.x.assign(150, 1.0);
  s.x_dot.assign(150, 2.0);
  s.x_ddot.assign(150, 3.0);
  s.u.assign(12, 4.0);
  s.u_dot.assign(12, 5.0);
  s.energy_mode.assign(kDoubles - 3 * 150 - 2 * 12 - 3, 6.0);
  return s;
}

void BM_WriteTake(benchmark::State& state) {
  auto p = scole::dds::make_participant(scole::dds::Vendor::InProcess, 190);
  auto w = p->make_writer<PlantStateSample>("bench/plant_state");
  auto r = p->make_reader<PlantStateSample>("bench/plant_state");
  PlantStateSample s = plant_state();
  std::vector<PlantStateSample> got;
  for (auto _ : state) {
    ++s.step;
    w->write(s);
    got.clear();
    r->take(got, std::chrono::nanoseconds::zero());
    benchmark::DoNotOptimize(got.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_WriteTake);

void BM_PollEmpty(benchmark::State& state) {
  auto p = scole::dds::make_participant(scole::dds::Vendor::InProcess, 191);
  auto r = p->make_reader<PlantStateSample>("bench/plant_state");
  std::vector<PlantStateSample> got;
  for (auto _ : state) {
    benchmark::DoNotOptimize(r->take(got, std::chrono::nanoseconds::zero()));
  }
}
BENCHMARK(BM_PollEmpty);

}  // namespace

BENCHMARK_MAIN();
