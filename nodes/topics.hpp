// The topics of a SCOLE run and which member writes each: the application's wiring over the
// generic node runtime (common/lockstep knows only its own grant and status topics). Every
// node, the orchestrator, the recorder and the security set-up name topics from here.
//
//   topic                      sample              writer        readers
//   scole/plant_state          PlantState          plant         sensors
//   scole/design_model         DesignModel         plant         controllers (durable)
//   scole/measurement[/NODE]   Measurement         sensors       controllers
//   scole/command              Command             controllers   actuators (key: controller)
//   scole/shadow_command       Command             controllers   the recorder (shadow.csv)
//   scole/maneuver_command     ManeuverCommand     maneuver      actuators
//   scole/actuator_force       ActuatorForce       actuators     plant
//   scole/record/*             RecordBatch         the output's  the recorder
//   scole/swap_request, scole/swap_reply  SwapRequest, SwapReply  scole swap <-> orchestrator
#pragma once

#include "common/lockstep/lockstep.hpp"

namespace scole {

inline constexpr const char* kTopicPlantState = "scole/plant_state";
inline constexpr const char* kTopicMeasurement = "scole/measurement";
inline constexpr const char* kTopicCommand = "scole/command";
inline constexpr const char* kTopicManeuverCommand = "scole/maneuver_command";
inline constexpr const char* kTopicActuatorForce = "scole/actuator_force";
inline constexpr const char* kTopicDesign = "scole/design_model";
inline constexpr const char* kTopicShadowCommand = "scole/shadow_command";
inline constexpr const char* kTopicSwapRequest = "scole/swap_request";
inline constexpr const char* kTopicSwapReply = "scole/swap_reply";
// What the recorder takes: a recorded output's samples in batches (RecordBatch), from the
// member that writes the output (common/lockstep/record_batch.hpp).
inline constexpr const char* kTopicRecordPlantState = "scole/record/plant_state";
inline constexpr const char* kTopicRecordActuatorForce = "scole/record/actuator_force";
inline constexpr const char* kTopicRecordMeasurement = "scole/record/measurement";

// The member meant to write each topic's samples. Commands and shadow commands name their
// writer themselves (their `controller` key); swap requests come from no member.
inline lockstep::TopicWriters topic_writers() {
  return {{{kTopicPlantState, "plant"},
           {kTopicDesign, "plant"},
           {kTopicRecordPlantState, "plant"},
           {std::string(kTopicMeasurement) + "*", "sensors"},
           {kTopicRecordMeasurement, "sensors"},
           {kTopicManeuverCommand, "maneuver"},
           {kTopicActuatorForce, "actuators"},
           {kTopicRecordActuatorForce, "actuators"}}};
}

}  // namespace scole
