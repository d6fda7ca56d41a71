// `scole`: the front end. Parses the command line and calls scole::cli.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"scole: co-simulation of the SCOLE flexible spacecraft (Meirovitch & Quinn)"};
  app.require_subcommand(1);

  scole::cli::ModesOptions mo;
  CLI::App* modes = app.add_subcommand("modes", "free-free frequencies of the model vs Table 1");
  modes->add_option("--model", mo.model_path, "model file (default: the shipped model)");
  modes->add_flag("--json", mo.json, "print JSON");
  modes->add_option("--count", mo.count, "elastic modes to list")->check(CLI::Range(1, 100000));

  scole::cli::CalibrateOptions co;
  CLI::App* cal = app.add_subcommand("calibrate", "fit the model's unknown parameters to Table 1");
  cal->add_option("--model", co.start_path, "starting model (default: models/scole_start.toml)");
  cal->add_option("--out", co.out_path, "calibrated model file to write")->required();
  cal->add_option("--max-iter", co.max_iterations, "iteration limit")->check(CLI::Range(1, 100000));
  cal->add_flag("--quiet", co.quiet, "no progress lines");

  scole::cli::RunOptions ro;
  CLI::App* run = app.add_subcommand("run", "run a scenario (default: " "fig6_roll30_udc10)");
  run->add_option("scenario", ro.scenario, "scenario name in scenarios/ or a file");
  run->add_option("--out", ro.out_dir, "output directory (default: out/<scenario>)");
  run->add_flag("--inprocess", ro.inprocess, "run every component in this process");
  run->add_option("--dds", ro.dds, "DDS vendor: cyclone, fastdds or mixed");
  run->add_flag("--no-dofs", ro.no_dofs, "leave the node displacements out of record.csv");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*modes) return scole::cli::modes(mo, std::cout);
    if (*cal) return scole::cli::calibrate(co, std::cout);
    if (*run) return scole::cli::run(ro, std::cout);
  } catch (const std::invalid_argument& e) {
    std::cerr << "scole: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "scole: failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
