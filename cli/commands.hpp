// The `scole` front end's subcommands as functions (the executable only parses options).
// Each returns the process exit code; user errors are reported on stderr with what is wrong.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "analysis/replay.hpp"
#include "run/distributed.hpp"

namespace scole::cli {

struct ModesOptions {
  std::string model_path;  // empty: the shipped default model
  bool json = false;
  int count = 20;  // elastic modes listed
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
  std::string scenario;  // name in scenarios/ or a path; empty: the default scenario
  std::string out_dir;   // empty: out/<scenario name>
  bool inprocess = false;
  std::string dds = "cyclone";
  bool no_dofs = false;
  bool no_plots = false;
  long long steps = -1;            // override of the scenario's step count
  bool allow_long = false;         // run more than kLongRunSteps steps
  std::vector<std::string> given;  // the options given on the command line ("--run-id", ...)
  std::string record = "csv";      // csv, hdf5 or both (record.csv, record.h5)
  double realtime = 0;             // > 0: paced to wall time x this (--realtime [FACTOR])
  // Distributed runs only: domain, grant window, step deadline, record batching, DDS
  // profile, run id (scenario_path, out_dir, record_dofs, steps and dds are set from the above).
  distributed::Options d;
};
// A run of more steps than this needs allow_long (--allow-long): an error otherwise, with the
// estimate of its record's size.
constexpr long long kLongRunSteps = 10'000'000;
int run(const RunOptions& o, std::ostream& out);

struct SwapOptions {
  distributed::SwapRequestOptions request;  // wait_done is !no_wait
  bool no_wait = false;                     // return once scheduled
  bool json = false;
};
// 0: taken over (or scheduled with no_wait); 2: bad options or refused by the run; 1: no
// reply.
int swap(const SwapOptions& o, std::ostream& out);

// PNG figures of a run's record (gnuplot); the results page of every Sec. VII case.
int plot(const std::string& dir, std::ostream& out);
int paper(const std::string& dir, std::ostream& out, bool full_order = false,
          const std::string& page = "");

struct SweepOptions {
  std::string file;       // SWEEP.toml
  std::string out_dir;    // empty: out/sweep_<file stem>
  int jobs = 0;           // parallel cases here (0: the sweep's, else the cores)
  int case_index = -1;    // >= 0: run that case alone (a Slurm array task)
  bool collect = false;   // only the table from the cases' summaries
  bool slurm = false;     // submit as a Slurm job array
  std::string partition;  // Slurm partition (empty: the default)
  bool wait = false;      // --slurm: wait for the table
  std::string scole_exe;  // this executable (for the Slurm tasks)
};
// 0: every case done; 4: some case failed; 2: bad sweep file.
int sweep(const SweepOptions& o, std::ostream& out);

// scole replay: 0 identical; 4 the replayed commands differ from the record (the first step
// and channel printed with both values); 2 bad input (the file and key named).
struct ReplayOptions {
  replay::Options options;
  bool json = false;
};
int replay(const ReplayOptions& o, std::ostream& out);

struct BenchOptions {
  std::string scenario;         // empty: the default scenario if its controller exists, else fig5
  long long steps = 2000;       // lockstep steps per vendor combination
  long long roundtrips = 2000;  // ping-pong round trips per vendor pair
  bool memory = true;           // the 1,000 vs 100,000 step streaming check
  int domain = 220;             // first of the DDS domains used (6 consecutive)
  bool per_node = true;         // 12 per-node controller processes
  bool swap = true;             // live swap latency
  bool ring = true;             // the bare DDS rings (scole-ring), the transport's floor
  bool secure = true;           // the lockstep runs with DDS Security against plain
  int repeats = 3;              // lockstep runs per vendor combination, ring segments
  int pin_chain = -1;           // every run's chain (and every ring member) on this CPU
};
int bench(const BenchOptions& o, std::ostream& out);

}  // namespace scole::cli
