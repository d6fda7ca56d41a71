// The component processes of a distributed run and the conversions between the physics'
// values and the DDS samples (bit-exact copies into owned Eigen storage). Each process builds
// its parts from the same scenario file and computes exactly what run_inprocess computes.
//
//   process      in (topic, sample)                         out (topic, sample)
//   plant        actuator_force ActuatorForce(k)             plant_state PlantState(k+1)
//                                                            design_model DesignModelSample (durable)
//   sensors      plant_state PlantState(k)                   measurement Measurement(k)
//   controller   design_model (durable), measurement(k)      command Command(k)
//   maneuver     (grants only)                               maneuver_command ManeuverCommand(k)
//   actuators    command Command(k),                         actuator_force ActuatorForce(k)
//                maneuver_command ManeuverCommand(k)
//   every one    grant StepGrant                             status Status
//
// Step k is granted: sensors measure k, the controller commands k, the maneuver process issues
// maneuver_command(setup, k) (it runs ahead up to the grant), the actuators act over
// [t_k, t_k+1] and the plant advances to k+1 (PlantState(0) needs grant 0).
#pragma once

#include <string>

#include "components.hpp"
#include "dds/transport.hpp"
#include "lockstep/lockstep.hpp"
#include "simulation.hpp"

namespace scole::distributed {

dds::PlantStateSample to_sample(const std::string& run_id, long long k, const PlantOutput& o);
PlantOutput from_sample(const dds::PlantStateSample& s);
dds::ActuatorForceSample to_sample(const std::string& run_id, const ActuatorStep& a);
ActuatorStep from_sample(const dds::ActuatorForceSample& s);
dds::DesignModelSampleData to_sample(const std::string& run_id, const DesignModel& d);
DesignModel from_sample(const dds::DesignModelSampleData& s);

// Checks of an input sample against the run's sizes: "" or what is wrong.
std::string check_plant_state(const dds::PlantStateSample& s, int dof);
std::string check_values(const std::vector<double>& v, std::size_t n, const char* what);
std::string check_actuator_force(const dds::ActuatorForceSample& s, int actuators);

// The scenario a process runs: load_scenario(path) with the step count overridden when >= 0.
Scenario load_for_run(const std::string& path, long long steps);

// A component process's main: parses the options (lockstep::parse_process_options), applies
// the loopback DDS configuration and runs `component`. Returns the exit code: 0 after a
// finished run, 1 on an error (printed on stderr), 2 on a bad option.
int component_main(const std::string& component, int argc, char** argv);

}  // namespace scole::distributed
