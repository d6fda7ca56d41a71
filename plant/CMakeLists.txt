# plant: the SCOLE finite-element model, eigen-analysis, calibration (scole_plant), the
# maneuvering flexible-body dynamics (perturbation and quasi-modal equations, CVODE:
# scole_dynamics), both without DDS. The plant node is in nodes/plant.
add_library(scole_plant STATIC
  structure.cpp
  fem.cpp
  lumped_mass.cpp
  scole_model.cpp
  modes.cpp
  calibrate.cpp
  rotating.cpp
)
target_link_libraries(scole_plant PUBLIC scole_includes Eigen3::Eigen scole_actuators PRIVATE Spectra::Spectra scole_toml scole_paths)

add_library(scole_dynamics STATIC dynamics.cpp)
target_link_libraries(scole_dynamics
  PUBLIC scole_plant
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared)
