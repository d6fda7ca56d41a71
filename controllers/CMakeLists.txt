# controllers: maneuver command, natural control, pole allocation, UDC. No DDS.
add_library(scole_controllers STATIC
  maneuver.cpp
  control_laws.cpp
  modal_estimation.cpp
  laws.cpp
)
target_include_directories(scole_controllers PUBLIC ${SCOLE_SOURCE_DIR})
target_link_libraries(scole_controllers PUBLIC Eigen3::Eigen)

# scole-controller: the controller process of a distributed run (logic in orchestrator/processes.cpp).
add_executable(scole-controller controller_process.cpp)
target_link_libraries(scole-controller PRIVATE scole_distributed)

# scole-maneuver: the maneuver command process of a distributed run (logic in orchestrator/processes.cpp).
add_executable(scole-maneuver maneuver_process.cpp)
target_link_libraries(scole-maneuver PRIVATE scole_distributed)
