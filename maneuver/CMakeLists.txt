# maneuver: the minimum-time rigid-body maneuver (bang-bang about the slew axis, discrete-time
# switching; no DDS). The maneuver node is in nodes/maneuver.
add_library(scole_maneuver STATIC maneuver.cpp)
target_link_libraries(scole_maneuver PUBLIC scole_includes Eigen3::Eigen)
