// The actuators' sample: ActuatorForce (actuators -> plant, recorder), the exact force profile
// of one step, converted bit-exactly to and from an ActuatorStep, and its check.
#pragma once

#include <string>

#include "actuators/actuator.hpp"
#include "common/dds/transport.hpp"

namespace scole {

dds::ActuatorForceSample to_sample(const std::string& run_id, const ActuatorStep& a);
ActuatorStep from_sample(const dds::ActuatorForceSample& s);
// The same into objects kept from step to step (no allocation once sized).
void to_sample(const std::string& run_id, const ActuatorStep& a, dds::ActuatorForceSample& s);
void from_sample(const dds::ActuatorForceSample& s, ActuatorStep& a);
// "" or what is wrong with an ActuatorForce of `actuators` actuators (+ the disturbance column).
std::string check_actuator_force(const dds::ActuatorForceSample& s, int actuators);

}  // namespace scole
