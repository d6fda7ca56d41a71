// Replay of one component against a record (`scole replay RECORD --component controller`):
// the measurements a recorded run's controllers saw (measurements.csv, or record.h5
// /measurement/y) are fed, step by step, to controller nodes alone (the project's
// ControllerNode on the in-process bus, driven by the node runtime: the same code as a run),
// and the feedback commands they give are compared, bit for bit, with the ones the record holds
// (commands.csv, or record.h5 /command/feedback). No plant, sensors or actuators run.
//
//   out  scole/design_model               DesignModelSample  built from the record's scenario
//   out  scole/grant                      StepGrant          every recorded step, the swaps
//   out  scole/measurement[/<actuator>]   Measurement(k)     the recorded channels
//   in   scole/command, scole/shadow_command                 the replayed commands
//
// `--component actuators`: the actuators node alone, fed the recorded commands (commands.csv,
// one sample per active controller instance) and the maneuver node's commands (a function of
// the scenario), its force at the end of each step compared with the record's (record.csv
// force_*, record.h5 /force, row k + 1).
//
// The controllers replayed: the ones that drove the recorded run (each at the steps it was
// active: the scenario's swaps and the live ones of summary.json), or the one named (its
// commands on its own actuators, active or in shadow). The scenario: the record's (record.h5
// holds its text; for CSV the file summary.json names, or scenario.toml beside the record),
// optionally edited (KEY=VALUE, as a sweep edits it), e.g. another gain.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace scole::replay {

struct Options {
  std::string record;                    // a run's directory, or its record.h5 or a CSV in it
  std::string component = "controller";  // controller or actuators
  std::string controller;                // empty: the controllers of the recorded run
  std::vector<std::string> set;          // KEY=VALUE edits of the scenario ("controller.R=0.02")
  std::string scenario;                  // the scenario file instead of the record's
  std::string format;                    // csv or hdf5; empty: CSV when its files are there
};

struct Result {
  std::string format;                    // csv or hdf5
  std::vector<std::string> files;        // the files read
  std::string scenario;                  // its name
  std::vector<std::string> controllers;  // the instances replayed
  long long steps = 0;                   // steps compared
  std::size_t channels = 0;              // actuator channels compared per step
  bool identical = true;
  // The first difference: step, channel (actuator), the record's key, both values.
  long long step = -1;
  std::string channel, key;
  double recorded = 0, replayed = 0;
  nlohmann::json json() const;
};

// Throws std::invalid_argument naming the file and key when the record or an option is bad
// (missing file, unknown component or controller, columns missing or of the wrong count, a
// channel the controller reads that the record does not hold, a truncated or corrupt file).
Result run(const Options& o);

}  // namespace scole::replay
