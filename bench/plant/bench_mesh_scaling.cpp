// Time and memory of the eigen-analysis as the mesh grows: the SCOLE model refined up to the
// model file's limits (mast 200 elements, 50 per antenna tube: 4,770 DOF) and a single free
// steel tube up to 2,000 elements (12,006 DOF). Each size runs in its own child process, so the
// peak resident memory (getrusage of the child) is that size's alone.
// Run: build/bin/bench_mesh_scaling [--dense-max-dof N]   (prints a table; never fails)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "plant/fem.hpp"
#include "plant/modes.hpp"
#include "plant/scole_model.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

scole::Structure scole_mesh(int mast, int tube) {
  scole::ScoleParams p =
      scole::load_model_file(std::string(SCOLE_SOURCE_DIR) + "/models/scole.toml").params;
  p.mast_elements = mast;
  p.antenna_elements_per_tube = tube;
  return scole::build_structure(p);
}

scole::Structure free_tube(int n) {
  scole::Structure s;
  s.materials["steel"] = {"steel", 4.176e9, 1.6128e9, 15.23};
  for (int i = 0; i <= n; ++i)
    s.nodes.push_back({"n" + std::to_string(i), Eigen::Vector3d(10.0 * i / n, 0, 0)});
  for (int i = 0; i < n; ++i)
    s.elements.push_back(
        {"e" + std::to_string(i), i, i + 1, scole::TubeSection{0.1, 0.01}, "steel"});
  return s;
}

// One measurement, in this (child) process: assembly and the lowest 16 modes (10 elastic).
void measure(const char* label, const scole::Structure& s, bool dense) {
  const auto t0 = Clock::now();
  double t_asm = 0, t_eig = 0, f1 = 0, f10 = 0;
  long nnz = 0;
  if (dense) {
    const scole::FEModel fe = scole::assemble(s);
    t_asm = seconds_since(t0);
    scole::ModalOptions o;
    o.solver = scole::EigenSolver::Dense;
    const auto t1 = Clock::now();
    const scole::ModalAnalysis ma = scole::modal_analysis(fe, 16, o);
    t_eig = seconds_since(t1);
    f1 = ma.freq_hz(6);
    f10 = ma.freq_hz(15);
  } else {
    const scole::SparseFEModel fe = scole::assemble_sparse(s);
    t_asm = seconds_since(t0);
    nnz = fe.K.nonZeros();
    const auto t1 = Clock::now();
    const scole::ModalAnalysis ma = scole::modal_analysis(fe, 16);
    t_eig = seconds_since(t1);
    f1 = ma.freq_hz(6);
    f10 = ma.freq_hz(15);
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("%-22s %6s %7d %9ld %9.3f %9.3f %9.1f %12.6f %12.6f\n", label,
              dense ? "dense" : "sparse", s.dof(), nnz, t_asm, t_eig, ru.ru_maxrss / 1024.0, f1,
              f10);
  std::fflush(stdout);
}

void in_child(const char* label, const scole::Structure& s, bool dense) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    measure(label, s, dense);
    std::_Exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
}

}  // namespace

int main(int argc, char** argv) {
  int dense_max = 3000;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--dense-max-dof") == 0) dense_max = std::atoi(argv[i + 1]);
  std::printf(
      "lowest 16 modes (6 rigid, 10 elastic); times in s, peak RSS in MiB of a process "
      "that does only this\n");
  std::printf("%-22s %6s %7s %9s %9s %9s %9s %12s %12s\n", "mesh", "solver", "DOF", "nnz(K)",
              "assemble", "eigen", "RSS", "f1 (Hz)", "f10 (Hz)");
  const int scole_meshes[][2] = {{5, 2}, {20, 8}, {40, 16}, {80, 32}, {200, 50}};
  for (const auto& m : scole_meshes) {
    const scole::Structure s = scole_mesh(m[0], m[1]);
    const std::string label =
        "scole mast " + std::to_string(m[0]) + " tube " + std::to_string(m[1]);
    if (s.dof() <= dense_max) in_child(label.c_str(), s, true);
    in_child(label.c_str(), s, false);
  }
  for (int n : {200, 500, 1000, 2000}) {
    const scole::Structure s = free_tube(n);
    const std::string label = "free tube " + std::to_string(n);
    if (s.dof() <= dense_max) in_child(label.c_str(), s, true);
    in_child(label.c_str(), s, false);
  }
  return 0;
}
