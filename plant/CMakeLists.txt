# plant: the SCOLE finite-element model, eigen-analysis, calibration, and the maneuvering
# flexible-body dynamics (perturbation and quasi-modal equations, CVODE). No DDS.
add_library(scole_plant STATIC
  structure.cpp
  fem.cpp
  scole_model.cpp
  modes.cpp
  calibrate.cpp
  rotating.cpp
  dynamics.cpp
)
target_include_directories(scole_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${SCOLE_SOURCE_DIR})
target_link_libraries(scole_plant
  PUBLIC Eigen3::Eigen scole_actuators
  PUBLIC tomlplusplus::tomlplusplus
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared)
target_compile_definitions(scole_plant PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")

# scole-plant: the plant process of a distributed run (logic in orchestrator/processes.cpp).
add_executable(scole-plant plant_process.cpp)
target_link_libraries(scole-plant PRIVATE scole_distributed)
