// Which controller drives which actuators at a step: the scenario's controllers (active from
// step 0 or standby), their processes (instances), and the swaps decided so far. Every
// process of a run derives the same answer from the scenario and the swap list the grants
// carry, so a swap takes effect at the same step everywhere. Knows nothing of DDS.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controllers/controller.hpp"
#include "scenario/scenario.hpp"

namespace scole {

// One controller process: a whole controller, or (per_node) one actuator of it.
struct ControllerInstance {
  std::string name;            // component name: the controller's, or "<controller>.<actuator>"
  int def = 0;                 // index into Scenario::controllers
  std::vector<int> actuators;  // indices into Scenario::actuators, ascending
  bool per_node = false;
};

std::vector<ControllerInstance> instances_of(const Scenario& sc, int def);
// Every instance of every controller, in controller order.
std::vector<ControllerInstance> all_instances(const Scenario& sc);
// Throws std::invalid_argument naming an unknown instance.
ControllerInstance find_instance(const Scenario& sc, const std::string& name);

// The controllers a run starts with: the active ones, the targets of the scenario's swaps and
// the fallback standby (the others start when a live swap names them).
std::vector<int> startup_defs(const Scenario& sc);
std::vector<ControllerInstance> startup_instances(const Scenario& sc);

// The collocated {displacement, velocity, acceleration} channels of actuator `a` (indices into
// d's sensors): what a per-node controller reads.
std::vector<int> node_channels(const DesignModel& d, int a);

class Roster {
 public:
  // Starts from the scenario's active controllers and its [[swap]] entries (checked: throws
  // std::invalid_argument naming a bad one).
  explicit Roster(const Scenario& sc);
  const std::vector<SwapEntry>& swaps() const { return swaps_; }
  // "" when `e` can be added after the swaps so far, else why not. An empty e.from is filled
  // with the active controller that drives exactly the actuators of e.to.
  std::string check(SwapEntry& e) const;
  void add(const SwapEntry& e);
  // Replaces the swap list by the one a grant carries; throws std::invalid_argument if it
  // does not extend the current list consistently.
  void set(const std::vector<std::int64_t>& step, const std::vector<std::string>& from,
           const std::vector<std::string>& to);
  bool active(int def, long long k) const;
  std::vector<int> active_defs(long long k) const;  // ascending
  // Whether `def` drives at step k or, by a swap known now, at a later step.
  bool active_from(int def, long long k) const;
  // Whether a swap known now, after step k, retires `def`.
  bool retires_after(int def, long long k) const;
  // Every controller that is active at some step (the ones a run may have to start).
  std::vector<int> ever_active() const;

 private:
  const Scenario* sc_;
  std::vector<SwapEntry> swaps_;
};

// Puts an instance's commands (one per its actuator, in its order) into the feedback vector of
// every actuator.
void scatter(const ControllerInstance& inst, const double* values, Eigen::VectorXd& fb);

// The controller a scenario names ("none": zero commands), from the design model alone (what
// a controller process on another machine receives).
std::unique_ptr<Controller> make_controller(const DesignModel& d, const ControllerSettings& c);

// A controller instance ready to compute: the channels it reads and its law, built from the
// design model alone (what a controller process on another machine receives).
struct InstanceLaw {
  ControllerInstance inst;
  std::vector<int> sensors;  // indices into the design's sensor channels, in the order read
  std::unique_ptr<Controller> law;
};
// Builds a law from an instance's part of the design model (its sensor channels and actuators)
// and the scenario's settings of its controller: make_controller, or a law of one's own.
using LawFactory =
    std::function<std::unique_ptr<Controller>(const DesignModel&, const ControllerSettings&)>;
// Throws std::invalid_argument when the law cannot serve these channels.
InstanceLaw make_instance_law(const DesignModel& d, const Scenario& sc,
                              const ControllerInstance& inst, const LawFactory& make = nullptr);
// Builds the law of every controller of the scenario the project can build, standbys
// included, so that one that cannot be built is an error before the run starts. Throws
// std::invalid_argument "<scenario file>: controller '<name>': <what, naming the keys>".
void check_controllers(const Scenario& sc, const DesignModel& d);
// A controller of type "external": its law is computed by a process built outside the project
// (examples/outside_controller), which the run starts through [[launch]] or which joins it;
// the orchestrator cannot build it to check it, and an in-process run cannot run it.
bool is_external(const ControllerDef& def);

// summary.json's "swaps": [{step, from, to, how}].
nlohmann::json swaps_json(const std::vector<SwapEntry>& swaps);

}  // namespace scole
