// Sweeps and Monte Carlo (scole sweep SWEEP.toml): a base scenario, keys with value lists (every
// combination) and keys drawn from seeded distributions ([random], `cases` draws per
// combination). The cases run in process, in parallel on this machine (bounded by its cores),
// or as a Slurm job array (sbatch); one table of every case's summary: sweep.csv, sweep.h5.
//
//   [sweep]   scenario = "fig6_roll30_udc10"   base: a name in scenarios/ or a path beside the file
//             steps = 200                       optional: override of the step count
//             jobs = 2                          optional: parallel cases (default: the cores)
//             record = "none"                   none (summary only), csv, hdf5 or both per case
//             plot = ["peak_energy", "effort"]  optional: sweep.png, a panel per metric
//             plot_x = "controller.R"           its x axis: a varying key or "case" (default:
//                                               the key when one varies, else the case index)
//   [values]  "controller.R" = [0.01, 0.1]      every combination of the lists
//   [random]  seed = 7                          the draws' seed
//             cases = 8                         draws per combination
//             "scenario.seed" = { uniform_int = [0, 1000000] }
//             "controller.R"  = { uniform = [0.005, 0.05] }   (also normal = [mean, std])
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace scole::sweep {

struct Case {
  int index = 0;
  std::vector<std::pair<std::string, std::string>> keys;  // key, value as TOML
  std::string scenario_text;                              // the base with the keys set
};

struct Sweep {
  std::string file;       // the sweep file
  std::string base_path;  // the base scenario's file
  long long steps = -1;
  int jobs = 0;  // 0: the cores
  std::string record = "none";
  std::vector<std::string> plot;       // the metrics drawn in sweep.png (empty: no plot)
  std::string plot_x;                  // "case" or a key of key_names
  std::vector<std::string> key_names;  // every key that varies, in the table's order
  std::vector<Case> cases;
};

// Reads and expands the sweep file; throws std::invalid_argument naming the file and key.
Sweep load(const std::string& path);
// The metrics of the table (and of `plot`): summary.json's keys, and the antenna's peak
// rotations antenna_rotation_peak_{x0,y0,z0}.
std::vector<std::string> metric_names();

// One case in process; writes DIR/case_NNNN/{scenario.toml, summary.json[, record]} and returns
// the summary.
nlohmann::json run_case(const Sweep& s, int index, const std::string& out_dir);

// Every case on this machine in parallel (`jobs` threads; 0: the sweep's or the cores),
// progress on `progress` (null: none); then the table. Returns the number of failed cases.
int run_local(const Sweep& s, const std::string& out_dir, int jobs, std::ostream* progress);

// The table of every case's summary from DIR/case_*/summary.json: DIR/sweep.csv (and sweep.h5
// when HDF5 is built), and DIR/sweep.png (gnuplot) of the metrics in `plot` over plot_x, the
// failed cases left out. Returns the number of cases missing or failed; throws
// plot::PlotError when gnuplot fails.
int collect(const Sweep& s, const std::string& out_dir, std::ostream* progress);

// As a Slurm job array: writes DIR/slurm/array.sh (one task a case: scole sweep FILE --case
// $SLURM_ARRAY_TASK_ID) and DIR/slurm/collect.sh (after every task: scole sweep FILE --collect),
// submits both with sbatch; with `wait` waits for the table (sbatch --wait). Returns the exit
// code (0: submitted, or with wait: every case done).
struct SlurmOptions {
  std::string scole_exe;  // this executable
  std::string partition;  // empty: the cluster's default
  int max_parallel = 0;   // %N of the array (0: no limit)
  bool wait = false;
  std::string sbatch = "sbatch";
};
int run_slurm(const Sweep& s, const std::string& out_dir, const SlurmOptions& o, std::ostream& out);

}  // namespace scole::sweep
