// Eigen-analysis time and DOF count of the default model, and how they grow with the mesh.
// Run: build/bin/bench_modes   (prints a table; never fails)
#include <benchmark/benchmark.h>

#include "plant/fem.hpp"
#include "plant/modes.hpp"
#include "plant/scole_model.hpp"

namespace {

scole::ScoleParams params(int refine) {
  scole::ScoleParams p =
      scole::load_model_file(std::string(SCOLE_SOURCE_DIR) + "/models/scole.toml").params;
  if (refine > 0) {
    p.antenna_elements_per_tube = refine;
    p.mast_elements = 5 * refine;
  }
  return p;
}

// The shipped model as it is.
void BM_ModalAnalysisDefault(benchmark::State& state) {
  const scole::FEModel fe = scole::assemble(scole::build_structure(params(0)));
  for (auto _ : state) {
    scole::ModalAnalysis ma = scole::modal_analysis(fe);
    benchmark::DoNotOptimize(ma.freq_hz.data());
  }
  state.counters["dof"] = fe.dof();
}
BENCHMARK(BM_ModalAnalysisDefault)->Unit(benchmark::kMillisecond);

// Assembly alone.
void BM_AssembleDefault(benchmark::State& state) {
  const scole::Structure s = scole::build_structure(params(0));
  for (auto _ : state) {
    scole::FEModel fe = scole::assemble(s);
    benchmark::DoNotOptimize(fe.K.data());
  }
  state.counters["dof"] = s.dof();
}
BENCHMARK(BM_AssembleDefault)->Unit(benchmark::kMicrosecond);

// Mesh refinement: N elements per antenna tube and 5 N on the mast.
void BM_ModalAnalysisRefined(benchmark::State& state) {
  const scole::FEModel fe = scole::assemble(scole::build_structure(params(state.range(0))));
  for (auto _ : state) {
    scole::ModalAnalysis ma = scole::modal_analysis(fe);
    benchmark::DoNotOptimize(ma.freq_hz.data());
  }
  state.counters["dof"] = fe.dof();
}
BENCHMARK(BM_ModalAnalysisRefined)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
