// The `scole` front end's subcommands as functions (the executable only parses options).
// Each returns the process exit code; user errors are reported on stderr with what is wrong.
#pragma once

#include "distributed.hpp"
#include <ostream>
#include <string>

namespace scole::cli {

struct ModesOptions {
  std::string model_path;  // empty: the shipped default model
  bool json = false;
  int count = 20;          // elastic modes listed
  // Mesh refinement study: the model's mesh, then the mast and every antenna tube with 2x,
  // 4x, ... as many elements (refine_levels meshes in all); the first ten elastic frequencies
  // at each, their error against Table 1 and their change from the mesh before.
  bool refine = false;
  int refine_levels = 5;
};
int modes(const ModesOptions& o, std::ostream& out);

struct CalibrateOptions {
  std::string start_path;  // empty: models/scole_start.toml
  std::string out_path;    // required
  int max_iterations = 200;
  bool quiet = false;
};
int calibrate(const CalibrateOptions& o, std::ostream& out);

struct RunOptions {
  std::string scenario;    // name in scenarios/ or a path; empty: the default scenario
  std::string out_dir;     // empty: out/<scenario name>
  bool inprocess = false;
  std::string dds = "cyclone";
  bool no_dofs = false;
  bool no_plots = false;
  long long steps = -1;           // override of the scenario's step count
  // Distributed runs only: domain, grant window, step deadline, record batching, DDS
  // profile, run id (scenario_path, out_dir, record_dofs, steps and dds are set from the above).
  distributed::Options d;
};
int run(const RunOptions& o, std::ostream& out);

struct SwapOptions {
  distributed::SwapRequestOptions request;  // wait_done is !no_wait
  bool no_wait = false;  // return once scheduled
  bool json = false;
};
// 0: taken over (or scheduled with no_wait); 3: refused or no reply; 2: bad options.
int swap(const SwapOptions& o, std::ostream& out);

// PNG figures of a run's record (gnuplot); the results page of every Sec. VII case.
int plot(const std::string& dir, std::ostream& out);
int paper(const std::string& dir, std::ostream& out);

struct BenchOptions {
  std::string scenario;           // empty: the default scenario if its controller exists, else fig5
  long long steps = 2000;         // lockstep steps per vendor combination
  long long roundtrips = 2000;    // ping-pong round trips per vendor pair
  bool memory = true;             // the 1,000 vs 100,000 step streaming check
  int domain = 220;               // first of the DDS domains used (6 consecutive)
  bool per_node = true;           // 12 per-node controller processes
  bool swap = true;               // live swap latency
};
int bench(const BenchOptions& o, std::ostream& out);

}  // namespace scole::cli
