// `scole`: the front end. Parses the command line and calls scole::cli.
#include <sched.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>

#include "bench/system/bench.hpp"
#include "cli/commands.hpp"
#include "common/lockstep/lockstep.hpp"
#include "common/paths/paths.hpp"
#include "record/record.hpp"

namespace {

// Every subcommand's options as the command line gives them.
struct Parsed {
  scole::cli::ModesOptions mo;
  scole::cli::CalibrateOptions co;
  scole::cli::RunOptions ro;
  scole::cli::SweepOptions wo;
  scole::cli::ReplayOptions rp;
  std::string plot_dir;
  std::string paper_dir = "out/paper";
  bool paper_full = false;
  std::string paper_page;
  scole::cli::SwapOptions so;
  scole::cli::BenchOptions bo;
  std::string pong_dds = "cyclone";
  int pong_domain = 0;
};

void define_modes(CLI::App& modes, Parsed& p) {
  scole::cli::ModesOptions& mo = p.mo;
  modes.add_option("--model", mo.model_path, "model file (default: the shipped model)");
  modes.add_flag("--json", mo.json, "print JSON");
  modes.add_option("--count", mo.count, "elastic modes to list")->check(CLI::Range(1, 100000));
  modes.add_flag("--refine", mo.refine,
                 "mesh study: the first ten elastic frequencies as the mesh is refined (x2 "
                 "per level), their error against Table 1 and change per level");
  modes.add_option("--levels", mo.refine_levels, "meshes in the --refine study (default 5)")
      ->check(CLI::Range(2, 8));
}

void define_calibrate(CLI::App& cal, Parsed& p) {
  scole::cli::CalibrateOptions& co = p.co;
  cal.add_option("--model", co.start_path, "starting model (default: models/scole_start.toml)");
  cal.add_option("--out", co.out_path, "calibrated model file to write")->required();
  cal.add_option("--max-iter", co.max_iterations, "iteration limit")->check(CLI::Range(1, 100000));
  cal.add_flag("--quiet", co.quiet, "no progress lines");
}

// What a run is and where its record goes.
void define_run_outputs(CLI::App& run, scole::cli::RunOptions& ro) {
  run.add_option("scenario", ro.scenario, "scenario name in scenarios/ or a file");
  run.add_option("--out", ro.out_dir, "output directory (default: out/<scenario>)");
  run.add_flag("--inprocess", ro.inprocess, "run every component in this process");
  run.add_option("--dds", ro.dds, "DDS vendor: cyclone, fastdds or mixed");
  run.add_flag("--no-dofs", ro.no_dofs, "leave the node displacements out of record.csv");
  run.add_flag("--no-plots", ro.no_plots, "do not draw the PNG figures");
  run.add_flag("--allow-long", ro.allow_long,
               "run more than 10,000,000 steps (without it such a run is refused)");
  run.add_option("--realtime", ro.realtime,
                 "pace the grants to the wall clock: FACTOR simulated seconds per wall second "
                 "(1 when given alone)")
      ->expected(0, 1)
      ->default_str("1")
      ->check(CLI::PositiveNumber);
  run.add_option("--record", ro.record,
                 "record format: csv (record.csv, the default), hdf5 (record.h5) or both");
}

// How a distributed run's processes meet, pace and record.
void define_run_distribution(CLI::App& run, scole::cli::RunOptions& ro) {
  run.add_option("--domain", ro.d.domain, "DDS domain id (default: the first free of 100..149)");
  run.add_option("--steps", ro.steps, "number of steps (default: the scenario's)");
  run.add_option("--grant-window", ro.d.grant_window, "steps granted ahead of the record")
      ->check(CLI::Range(1LL, scole::lockstep::kMaxGrantWindow));
  run.add_option("--record-batch", ro.d.record_batch,
                 "steps of the plant's states, the forces and the measurements each member "
                 "sends the recorder at once (default 8; the record is the same)")
      ->check(CLI::Range(1, 1024));
  run.add_option("--step-deadline-s", ro.d.step_deadline_s,
                 "a step not recorded within this time is a stall")
      ->check(CLI::Range(0.05, 3600.0));
  run.add_option("--lease-s", ro.d.lease_s,
                 "every member's liveliness lease (default: the scenario's faults.lease_s, 1 s)")
      ->check(CLI::Range(0.1, 60.0));
  run.add_option("--dds-profile", ro.d.dds_profile,
                 "DDS configuration in config/ (SCOLE_CONFIG_DIR): loopback (default) or a "
                 "filled unicast-peers profile for several hosts");
  run.add_option("--record-batch-us", ro.d.record_batch_us,
                 "recorder pause between takes while the grants are well ahead (0: none)")
      ->check(CLI::Range(0, 100000));

  run.add_option("--secure", ro.d.secure,
                 "DDS Security: sign (when given alone: every participant authenticated by the "
                 "run's own CA, its topics by permission, every message signed), encrypt (and "
                 "encrypted) or none (default: the scenario's 'scenario.secure')")
      ->expected(0, 1)
      ->default_str("sign");
  run.add_option("--pin-chain", ro.d.pin_chain,
                 "run the plant, sensors, controllers and actuators on this CPU, and the "
                 "orchestrator and maneuver on the others (for a run alone on a small machine; "
                 "default: no pinning)")
      ->check(CLI::Range(0, CPU_SETSIZE - 1));
  run.add_option("--run-id", ro.d.run_id,
                 "the run's id (default: <scenario>-<pid>-<ms>); scole swap and joining "
                 "components name the run by it");
}

void define_run(CLI::App& run, Parsed& p) {
  define_run_outputs(run, p.ro);
  define_run_distribution(run, p.ro);
}

void define_sweep(CLI::App& sweep, Parsed& p) {
  scole::cli::SweepOptions& wo = p.wo;
  sweep.add_option("file", wo.file, "the sweep file (SWEEP.toml)")->required();
  sweep.add_option("--out", wo.out_dir, "output directory (default: out/sweep_<file stem>)");
  sweep.add_option("--jobs", wo.jobs, "cases in parallel (default: the sweep's, else the cores)")
      ->check(CLI::Range(1, 1024));
  sweep.add_option("--case", wo.case_index, "run this case alone (a Slurm array task)")
      ->check(CLI::Range(0, 100000000));
  sweep.add_flag("--collect", wo.collect, "only write the table from the cases' summaries");
  sweep.add_flag("--slurm", wo.slurm, "submit the cases as a Slurm job array (sbatch)");
  sweep.add_option("--partition", wo.partition, "Slurm partition (default: the cluster's)");
  sweep.add_flag("--wait", wo.wait, "with --slurm: wait until the table is written");
}

void define_replay(CLI::App& replay, Parsed& p) {
  scole::cli::ReplayOptions& rp = p.rp;
  replay.add_option("record", rp.options.record, "the run's directory, record.h5 or a CSV in it")
      ->required();
  replay.add_option("--component", rp.options.component,
                    "the component replayed: controller (default) or actuators");
  replay.add_option("--controller", rp.options.controller,
                    "a controller of the scenario instead of the recorded run's");
  replay.add_option("--set", rp.options.set, "KEY=VALUE: change a scenario key (repeatable)");
  replay.add_option("--scenario", rp.options.scenario, "the scenario instead of the record's");
  replay.add_option("--format", rp.options.format, "csv or hdf5 (default: CSV when there)");
  replay.add_flag("--json", rp.json, "print the outcome as JSON");
}

void define_plot(CLI::App& plot, Parsed& p) {
  plot.add_option("dir", p.plot_dir, "the run's output directory")->required();
}

void define_paper(CLI::App& paper, Parsed& p) {
  paper.add_option("--out", p.paper_dir, "output directory (default: out/paper)");
  paper.add_flag("--full-order", p.paper_full,
                 "also run every case with the full-order plant and tabulate the differences");
  paper.add_option("--page", p.paper_page,
                   "also write the page to FILE (docs/paper.md), its figures beside it in FILE's "
                   "name without .md (docs/paper/)");
}

void define_swap(CLI::App& swap, Parsed& p) {
  scole::cli::SwapOptions& so = p.so;
  swap.add_option("--run", so.request.run_id, "run id (default: the only run going on here)");
  swap.add_option("--to", so.request.to, "the scenario's controller to swap in")->required();
  swap.add_option("--at-step", so.request.at_step,
                  "earliest takeover step (default: the next possible)")
      ->check(CLI::Range(0LL, 100000000LL));
  swap.add_option("--domain", so.request.domain,
                  "DDS domain of the run (default: from the run registry)")
      ->check(CLI::Range(0LL, scole::lockstep::kMaxDomain));
  swap.add_option("--dds", so.request.dds, "DDS vendor of this request: cyclone or fastdds");
  swap.add_option("--dds-profile", so.request.dds_profile,
                  "DDS configuration (default: the run's)");
  swap.add_option("--timeout-s", so.request.timeout_s, "give up waiting after this")
      ->check(CLI::Range(0.1, 3600.0));
  swap.add_option("--key-file", so.request.key_file,
                  "a file holding the run's swap key (default: its registry entry's)");
  swap.add_flag("--no-wait", so.no_wait, "return once the swap is scheduled");
  swap.add_flag("--json", so.json, "print the outcome as JSON");
}

void define_bench(CLI::App& bench, Parsed& p) {
  scole::cli::BenchOptions& bo = p.bo;
  bench.add_option("scenario", bo.scenario, "scenario (default: the default, else fig5)");
  bench.add_option("--steps", bo.steps, "lockstep steps per vendor combination")
      ->check(CLI::Range(10LL, 10000000LL));
  bench.add_option("--roundtrips", bo.roundtrips, "ping-pong round trips")
      ->check(CLI::Range(10LL, 10000000LL));
  bench.add_option("--domain", bo.domain, "first DDS domain used (6 consecutive)")
      ->check(CLI::Range(0, 224));
  bench.add_flag_callback(
      "--no-memory", [&bo] { bo.memory = false; }, "skip the 100,000-step memory check");
  bench.add_flag_callback(
      "--no-per-node", [&bo] { bo.per_node = false; },
      "skip the 12 per-node controller processes run");
  bench.add_flag_callback(
      "--no-swap", [&bo] { bo.swap = false; }, "skip the live swap latency");
  bench.add_flag_callback(
      "--no-ring", [&bo] { bo.ring = false; }, "skip the bare DDS rings (the transport's floor)");
  bench.add_flag_callback(
      "--no-secure", [&bo] { bo.secure = false; },
      "skip the lockstep runs with DDS Security (--secure) against plain");
  bench.add_option("--repeats", bo.repeats, "lockstep runs per vendor combination (spread)")
      ->check(CLI::Range(1, 50));
  bench
      .add_option("--pin-chain", bo.pin_chain,
                  "every lockstep run with --pin-chain CPU, and every ring member on that CPU")
      ->check(CLI::Range(0, CPU_SETSIZE - 1));
}

void define_pong(CLI::App& pong, Parsed& p) {
  pong.group("");
  pong.add_option("--dds", p.pong_dds, "vendor");
  pong.add_option("--domain", p.pong_domain, "DDS domain")->check(CLI::Range(0, 230));
}

int call_run(Parsed& p, const CLI::App& run) {
  for (const CLI::Option* opt : run.get_options())
    if (opt->count() > 0) p.ro.given.push_back(opt->get_name());
  return scole::cli::run(p.ro, std::cout);
}

int call_sweep(Parsed& p, const CLI::App&) {
  p.wo.scole_exe = scole::exe_dir() + "/scole";
  return scole::cli::sweep(p.wo, std::cout);
}

int call_pong(Parsed& p, const CLI::App&) {
  return scole::distributed::bench_pong(scole::dds::vendor_from_string(p.pong_dds),
                                        static_cast<std::uint32_t>(p.pong_domain));
}

// The subcommands in the order `scole --help` lists them.
struct Subcommand {
  const char* name;
  const char* description;
  void (*define)(CLI::App& sub, Parsed& p);     // its options
  int (*call)(Parsed& p, const CLI::App& sub);  // runs it; the exit code
  // It prints one line per stage: stdout is line-buffered, so that each shows at once when
  // it is a file or a pipe.
  bool line_buffered;
};
const Subcommand kSubcommands[] = {
    {"modes", "free-free frequencies of the model vs Table 1", define_modes,
     [](Parsed& p, const CLI::App&) { return scole::cli::modes(p.mo, std::cout); }, false},
    {"calibrate", "fit the model's unknown parameters to Table 1", define_calibrate,
     [](Parsed& p, const CLI::App&) { return scole::cli::calibrate(p.co, std::cout); }, true},
    {"run",
     "run a scenario (default: "
     "fig6_roll30_udc10)",
     define_run, call_run, false},
    {"sweep", "run a sweep or Monte Carlo of a scenario", define_sweep, call_sweep, true},
    {"replay", "feed a record's measurements to a controller alone; compare its commands",
     define_replay, [](Parsed& p, const CLI::App&) { return scole::cli::replay(p.rp, std::cout); },
     false},
    {"plot", "draw a run's record as PNG figures (gnuplot)", define_plot,
     [](Parsed& p, const CLI::App&) { return scole::cli::plot(p.plot_dir, std::cout); }, true},
    {"paper", "run every Sec. VII case; write paper.md", define_paper,
     [](Parsed& p, const CLI::App&) {
       return scole::cli::paper(p.paper_dir, std::cout, p.paper_full, p.paper_page);
     },
     true},
    {"swap", "swap a controller into a run going on", define_swap,
     [](Parsed& p, const CLI::App&) { return scole::cli::swap(p.so, std::cout); }, false},
    {"bench", "lockstep and round-trip benchmark (JSON)", define_bench,
     [](Parsed& p, const CLI::App&) { return scole::cli::bench(p.bo, std::cout); }, true},
    {"bench-pong", "the echo side of `scole bench`", define_pong, call_pong, false},
};

}  // namespace

int main(int argc, char** argv) {
  scole::lockstep::one_malloc_arena();  // before any thread (common/lockstep/lockstep.hpp)
  CLI::App app{"scole: co-simulation of the SCOLE flexible spacecraft (Meirovitch & Quinn)"};
  app.require_subcommand(1);
  Parsed p;
  std::vector<CLI::App*> subs;
  for (const Subcommand& s : kSubcommands) {
    subs.push_back(app.add_subcommand(s.name, s.description));
    s.define(*subs.back(), p);
  }

  bool known = false;
  for (const CLI::App* sub : app.get_subcommands({}))
    known = known || (argc > 1 && sub->check_name(argv[1]));
  if (argc > 1 && argv[1][0] != '-' && !known) {
    std::cerr << "scole: error: unknown subcommand '" << argv[1] << "' (see scole --help)\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; every usage error is bad input: 2.
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (size_t i = 0; i < subs.size(); ++i)
    if (*subs[i] && kSubcommands[i].line_buffered) std::setvbuf(stdout, nullptr, _IOLBF, 0);
  try {
    for (size_t i = 0; i < subs.size(); ++i)
      if (*subs[i]) return kSubcommands[i].call(p, *subs[i]);
  } catch (const std::invalid_argument& e) {
    std::cerr << "scole: error: " << e.what() << "\n";
    return 2;
  } catch (const scole::OutputError& e) {
    std::cerr << "scole: run failed: " << e.what() << "\n";
    return 4;
  } catch (const std::exception& e) {
    std::cerr << "scole: failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
