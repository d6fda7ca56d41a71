# controllers: maneuver command, natural control, pole allocation, UDC (no DDS); the controller
# node and the maneuver node with their processes.
add_library(scole_controllers STATIC
  maneuver.cpp
  control_laws.cpp
  modal_estimation.cpp
  laws.cpp
)
target_include_directories(scole_controllers PUBLIC $<BUILD_INTERFACE:${SCOLE_SOURCE_DIR}>)
target_link_libraries(scole_controllers PUBLIC Eigen3::Eigen)

# The controller node builds its law from the design model it receives: no FE code.
add_library(scole_controller_node STATIC controller_node.cpp)
target_link_libraries(scole_controller_node PUBLIC scole_lockstep scole_scenario scole_plant_samples)

add_library(scole_maneuver_node STATIC maneuver_node.cpp)
target_link_libraries(scole_maneuver_node PUBLIC scole_lockstep scole_scenario)

add_executable(scole-controller controller_main.cpp)
target_link_libraries(scole-controller PRIVATE scole_controller_node)

add_executable(scole-maneuver maneuver_main.cpp)
target_link_libraries(scole-maneuver PRIVATE scole_maneuver_node)
