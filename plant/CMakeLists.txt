# plant: the SCOLE finite-element model, eigen-analysis, calibration (scole_plant), the
# maneuvering flexible-body dynamics (perturbation and quasi-modal equations, CVODE:
# scole_dynamics), both without DDS; the plant node, its samples and its process.
add_library(scole_plant STATIC
  structure.cpp
  fem.cpp
  lumped_mass.cpp
  scole_model.cpp
  modes.cpp
  calibrate.cpp
  rotating.cpp
)
target_include_directories(scole_plant PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${SCOLE_SOURCE_DIR}>)
target_link_libraries(scole_plant PUBLIC Eigen3::Eigen scole_actuators PRIVATE Spectra::Spectra scole_toml scole_paths)

add_library(scole_dynamics STATIC dynamics.cpp)
target_link_libraries(scole_dynamics
  PUBLIC scole_plant
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared)

# PlantState and DesignModelSample to and from the plant's values.
add_library(scole_plant_samples STATIC plant_samples.cpp)
target_link_libraries(scole_plant_samples PUBLIC scole_lockstep scole_plant scole_controllers)

add_library(scole_plant_node STATIC plant_node.cpp)
target_link_libraries(scole_plant_node
  PUBLIC scole_lockstep scole_scenario scole_dynamics scole_plant_samples scole_actuator_samples)

add_executable(scole-plant main.cpp)
target_link_libraries(scole-plant PRIVATE scole_plant_node)
