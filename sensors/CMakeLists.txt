# sensors: sensor emulation (bias, counter-based Gaussian noise, quantization; no DDS). The
# sensors node is in nodes/sensors.
add_library(scole_sensors STATIC
  sensor.cpp
)
target_link_libraries(scole_sensors PUBLIC scole_includes)
target_link_libraries(scole_sensors PUBLIC Eigen3::Eigen)
