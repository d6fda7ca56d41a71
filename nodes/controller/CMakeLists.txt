# The controller node builds its law from the design model it receives: no FE code.
add_library(scole_controller_node STATIC controller_node.cpp)
target_link_libraries(scole_controller_node PUBLIC scole_lockstep scole_scenario scole_plant_samples)

add_executable(scole-controller main.cpp)
target_link_libraries(scole-controller PRIVATE scole_controller_node)
