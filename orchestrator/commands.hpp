// The `scole` front end's subcommands as functions (the executable only parses options).
// Each returns the process exit code; user errors are reported on stderr with what is wrong.
#pragma once

#include <ostream>
#include <string>

namespace scole::cli {

struct ModesOptions {
  std::string model_path;  // empty: the shipped default model
  bool json = false;
  int count = 20;          // elastic modes listed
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
};
int run(const RunOptions& o, std::ostream& out);

}  // namespace scole::cli
