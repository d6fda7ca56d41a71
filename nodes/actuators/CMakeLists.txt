# ActuatorForceSample to and from the actuators' force profiles.
add_library(scole_actuator_samples STATIC actuator_samples.cpp)
target_link_libraries(scole_actuator_samples PUBLIC scole_lockstep scole_actuators)

add_library(scole_actuators_node STATIC actuators_node.cpp)
target_link_libraries(scole_actuators_node
  PUBLIC scole_lockstep scole_scenario scole_actuator_samples)

add_executable(scole-actuators main.cpp)
target_link_libraries(scole-actuators PRIVATE scole_actuators_node)
