# actuators: first-order actuator dynamics (Eq. 27), saturation, failures (no DDS). The
# actuators node and the ActuatorForce sample are in nodes/actuators.
add_library(scole_actuators STATIC
  actuator.cpp
)
target_link_libraries(scole_actuators PUBLIC scole_includes)
target_link_libraries(scole_actuators PUBLIC Eigen3::Eigen)
