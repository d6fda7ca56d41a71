// A scenario: everything one run needs, read from a TOML file in scenarios/ and validated once.
// Units are in the key names. See scenarios/README.md for every key.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "actuators/actuator.hpp"
#include "plant/dynamics.hpp"
#include "sensors/sensor.hpp"

namespace scole {

enum class ManeuverRealization { Distributed, Shuttle };

struct ManeuverSettings {
  bool enabled = false;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double angle_rad = 0;
  double M_max_ftlb = 20;
  bool discrete_switching = true;  // decided at samples (Fig. 3a) or continuous (Fig. 3b, c)
  ManeuverRealization realization = ManeuverRealization::Shuttle;
  // realization = shuttle: the node whose moment actuators (or, with continuous switching, whose
  // applied moment) carry the maneuver; the shuttle by default.
  std::string moment_node = "shuttle";
  // realization = distributed: the relative error of each node's mass as the Eq. (22)
  // distribution sees it (+-error, the sign per node from a fixed sequence), 0 = exact.
  double distribution_mass_error = 0;
};

struct ActuatorEntry {
  std::string name, node;
  int dir = 0;
  double limit = std::numeric_limits<double>::infinity();  // output-equivalent, lbf or ft-lbf
  ActuatorSpec::Failure failure = ActuatorSpec::Failure::None;
  long long fail_step = -1;
};

struct SensorEntry {
  std::string name, node;
  int dir = 0;
  SensorSpec::Kind kind = SensorSpec::Kind::Displacement;
};

struct Disturbance {
  bool enabled = false;
  std::string node;
  int dir = 1;
  double force_lbf = 0;  // held over [start, start + duration)
  long long start_step = 0;
  long long duration_steps = 1;
};

struct ControllerSettings {
  std::string type = "none";              // none | udc | udc_decentralized | natural | ...
  std::map<std::string, double> numbers;  // law parameters (alpha_per_s, R, q, ...)
  std::map<std::string, std::string> words;
  std::string key = "controller";  // its table: "controller" or "controllers[i]"
};

// One controller of a scenario: a law driving a set of actuators, as one process or (per_node)
// as one process per actuator reading only its collocated sensor channels.
struct ControllerDef {
  std::string name;  // "controller" for [controller]; [[controllers]] name
  ControllerSettings law;
  std::vector<int> actuators;  // indices into Scenario::actuators, ascending
  bool per_node = false;
  bool active = false;  // drives its actuators from step 0 (else a standby)
  bool shadow = false;  // a standby started with the run, computing in shadow
};

// A controller swap: from `step` on, `to` drives the actuators `from` drove.
struct SwapEntry {
  long long step = 0;
  std::string from, to;
  std::string how = "scheduled";  // scheduled, live or fallback (summary.json only)
};

enum class ControllerFaultPolicy { Abort, Restart, Fallback };

struct FaultSettings {
  ControllerFaultPolicy controller = ControllerFaultPolicy::Abort;
  std::string fallback;  // the standby that takes over (policy fallback)
  int max_restarts = 3;  // per controller process (policy restart)
  double restart_timeout_s = 30;
  // The liveliness lease of every member's writers ('faults.lease_s', 0.1..60 s; scole run
  // --lease-s wins): a member that dies or stops, local or remote, is stated lost within
  // the lease plus 10 %, and the members end on their own when the orchestrator is gone.
  double lease_s = 1.0;
};

// How components are started: on this host by the orchestrator (the default), through a
// command template (e.g. ssh or ip netns exec), or by someone else (join: the orchestrator
// waits for them to join the run by its id).
struct LaunchEntry {
  std::vector<std::string> components;  // plant, sensors, maneuver, actuators, a controller
                                        // name, or "controllers" (every controller)
  std::string command;                  // template: {exe} {args} {component} {run_id} {domain}
  bool join = false;
  std::string exe;  // the program to start instead of scole-<component>
                    // (a component built outside the project); "": ours
};

struct Scenario {
  std::string name, description, source_path, model_path;
  std::string text;  // the scenario file's text as parsed (recorded with the run)
  long long dt_ns = 10'000'000;
  long long steps = 1000;
  int command_delay_steps = 0;
  PlantOptions plant;
  // [design] modes: the premaneuver modes (rigid ones included) of the design model the plant
  // publishes and the controllers are built from; 0 (the default) takes the plant's own
  // (plant.modes), so that the laws design on the plant they control. Fewer than the plant's
  // leaves the plant's higher modes uncontrolled and unmodeled (spillover, residual motion).
  int design_modes = 0;
  int design_modes_or_plant() const { return design_modes > 0 ? design_modes : plant.modes; }
  double max_relative_rotation_rad = 0.35;  // small-motion limit: antenna vs shuttle
  double max_displacement_ft = 2.0;         // small-motion limit: any node DOF
  ManeuverSettings maneuver;
  // Actuators: Eq. (27) per actuator, F' = a F + b F_c; the default b = -a gives unit
  // steady-state gain (a held command F_c yields the force F_c); limits act on F_c.
  double act_a_per_s = -10, act_b = 10;
  bool act_dynamics = true;
  std::string actuator_set;
  std::vector<ActuatorEntry> actuators;
  std::string sensor_set;
  std::vector<SensorEntry> sensors;
  double sensor_noise_std = 0, sensor_quantum = 0, sensor_bias = 0;
  std::uint64_t seed = 1;
  Disturbance disturbance;
  ControllerSettings controller;           // the law of controllers[0] ([controller])
  std::vector<ControllerDef> controllers;  // [controller] first, then [[controllers]]
  std::vector<SwapEntry> swaps;            // [[swap]], in step order
  FaultSettings faults;
  std::vector<LaunchEntry> launch;
  // DDS Security of a distributed run (`scole run --secure` overrides it): none, sign (every
  // participant authenticated, every message signed) or encrypt (encrypted as well).
  std::string secure = "none";

  double dt_s() const { return dt_ns * 1e-9; }
};

// The most steps a scenario can ask for (duration_s / dt_s).
constexpr long long kMaxScenarioSteps = 100'000'000;

// The index of the controller named `name` in sc.controllers, or -1.
int controller_index(const Scenario& sc, const std::string& name);

// Reads and validates; throws std::invalid_argument "<file>: <what is wrong, naming the key>".
Scenario load_scenario(const std::string& path);
Scenario parse_scenario(const std::string& text, const std::string& source_path);
// The scenario a process runs: load_scenario(path) with the step count overridden when >= 0.
Scenario load_for_run(const std::string& path, long long steps);
// A scenario name (e.g. "fig6_roll30_udc10") is looked up in scenarios/; a path is used as is.
std::string resolve_scenario(const std::string& name_or_path);
std::string scenarios_dir();
std::string default_scenario_name();

// The actuator sets of the paper, by name: shuttle6, scole10, scole12, distributed (every node
// DOF), none. With `limits` the saturation limits of Sec. VII (2 lb, 20 ft-lb, 0.15 lb).
std::vector<ActuatorEntry> actuator_set(const std::string& name, const Structure& s, bool limits);

}  // namespace scole
