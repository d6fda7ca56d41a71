# nodes: one folder per kind of component, each its node (lockstep::Node: ports and compute(k)),
# its sample conversions and a one-line main; the process is scole-<kind>. The nodes build
# their parts from the scenario's setup and know DDS only through the transport facade.
add_subdirectory(plant)
add_subdirectory(sensors)
add_subdirectory(actuators)
add_subdirectory(controller)
add_subdirectory(maneuver)

# The table of component kinds (components.hpp): what the conductors build and launch.
add_library(scole_components STATIC components.cpp)
target_link_libraries(scole_components
  PUBLIC scole_plant_node scole_sensors_node scole_controller_node scole_maneuver_node
         scole_actuators_node)
