# orchestrator: scenarios, the in-process runner, the record, and the `scole` front end.
add_library(scole_sim STATIC
  scenario.cpp
  roster.cpp
  simulation.cpp
  components.cpp
  report.cpp
  record.cpp
)
target_include_directories(scole_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${SCOLE_SOURCE_DIR})
target_link_libraries(scole_sim
  PUBLIC scole_plant scole_actuators scole_sensors scole_controllers nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)
target_compile_definitions(scole_sim PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")

add_library(scole_cli STATIC commands.cpp)
target_include_directories(scole_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scole_cli PUBLIC scole_sim PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(scole_cli PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")

add_executable(scole scole_main.cpp)
target_link_libraries(scole PRIVATE scole_cli CLI11::CLI11)

# scole_distributed: the component processes and the orchestrator of a distributed run
# (processes.hpp, distributed.hpp) over the DDS facade and the lock-stepped participant.
add_library(scole_distributed STATIC
  processes.cpp
  launch.cpp      # the run's child processes (spawn, reap, end) and the signal guard
  registry.cpp    # the run registry entry and the DDS domain lock
  members.cpp     # the members and their Status
  grants.cpp      # the grant window and the record
  swaps.cpp       # live swap requests
  faults.cpp      # fault policies, death and stall attribution
  summary.cpp     # the distributed run's summary.json keys
  distributed.cpp
  bench.cpp
)
target_include_directories(scole_distributed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scole_distributed PUBLIC scole_sim scole_lockstep)
target_link_libraries(scole_cli PRIVATE scole_distributed)
add_dependencies(scole scole-plant scole-sensors scole-controller scole-maneuver scole-actuators)
target_link_libraries(scole PRIVATE scole_distributed)
