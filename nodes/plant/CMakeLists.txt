# PlantState and DesignModelSample to and from the plant's values.
add_library(scole_plant_samples STATIC plant_samples.cpp)
target_link_libraries(scole_plant_samples PUBLIC scole_lockstep scole_plant scole_controllers)

add_library(scole_plant_node STATIC plant_node.cpp)
target_link_libraries(scole_plant_node
  PUBLIC scole_lockstep scole_scenario scole_dynamics scole_plant_samples scole_actuator_samples)

add_executable(scole-plant main.cpp)
target_link_libraries(scole-plant PRIVATE scole_plant_node)
