# actuators: first-order actuator dynamics (Eq. 27), saturation, failures. No DDS.
add_library(scole_actuators STATIC
  actuator.cpp
)
target_include_directories(scole_actuators PUBLIC ${SCOLE_SOURCE_DIR})
target_link_libraries(scole_actuators PUBLIC Eigen3::Eigen)

# scole-actuators: the actuators process of a distributed run (logic in orchestrator/processes.cpp).
add_executable(scole-actuators actuators_process.cpp)
target_link_libraries(scole-actuators PRIVATE scole_distributed)
