# sensors: sensor emulation (bias, counter-based Gaussian noise, quantization). No DDS.
add_library(scole_sensors STATIC
  sensor.cpp
)
target_include_directories(scole_sensors PUBLIC ${SCOLE_SOURCE_DIR})
target_link_libraries(scole_sensors PUBLIC Eigen3::Eigen)

# scole-sensors: the sensors process of a distributed run (logic in orchestrator/processes.cpp).
add_executable(scole-sensors sensors_process.cpp)
target_link_libraries(scole-sensors PRIVATE scole_distributed)
