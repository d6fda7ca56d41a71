add_library(scole_maneuver_node STATIC maneuver_node.cpp)
target_link_libraries(scole_maneuver_node PUBLIC scole_lockstep scole_scenario)

add_executable(scole-maneuver main.cpp)
target_link_libraries(scole-maneuver PRIVATE scole_maneuver_node)
