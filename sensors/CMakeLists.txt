# sensors: sensor emulation (bias, counter-based Gaussian noise, quantization; no DDS), the
# sensors node and its process.
add_library(scole_sensors STATIC
  sensor.cpp
)
target_include_directories(scole_sensors PUBLIC $<BUILD_INTERFACE:${SCOLE_SOURCE_DIR}>)
target_link_libraries(scole_sensors PUBLIC Eigen3::Eigen)

add_library(scole_sensors_node STATIC sensors_node.cpp)
target_link_libraries(scole_sensors_node PUBLIC scole_lockstep scole_scenario scole_plant_samples)

add_executable(scole-sensors main.cpp)
target_link_libraries(scole-sensors PRIVATE scole_sensors_node)
