# orchestrator: the record, the in-process run (the nodes on the in-process bus), the report,
# the orchestrator of a distributed run, and the `scole` front end.
add_library(scole_sim STATIC
  inprocess.cpp
  grants.cpp      # the grant window and the record (in process and distributed)
  plot.cpp        # gnuplot figures without a shell
  report.cpp      # a run's figures
  paper.cpp       # the results page of Sec. VII
  record.cpp
  measurements.cpp # the measurements the controllers saw, for the record
  sweep.cpp       # sweeps and Monte Carlo: in parallel here, or a Slurm job array
  pacing.cpp      # real-time pacing of the grants, lateness
  hdf5_record.cpp # record.h5: one dataset per quantity, chunked, flushed per block
  replay.cpp      # a recorded run's measurements fed to its controllers alone, compared
)
target_include_directories(scole_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${SCOLE_SOURCE_DIR})
target_link_libraries(scole_sim
  PUBLIC scole_scenario scole_plant_node scole_sensors_node scole_actuators_node
         scole_controller_node scole_maneuver_node nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)
target_compile_definitions(scole_sim PRIVATE SCOLE_VERSION="${PROJECT_VERSION}")
if(HDF5_FOUND)
  target_compile_definitions(scole_sim PRIVATE SCOLE_HAVE_HDF5)
  target_link_libraries(scole_sim PRIVATE hdf5::hdf5)
endif()

# scole_distributed: the orchestrator of a distributed run (distributed.hpp) in its parts, and
# the benchmark, over the DDS facade and the lock-stepped participant.
add_library(scole_distributed STATIC
  launch.cpp      # the run's child processes (spawn, reap, end) and the signal guard
  affinity.cpp    # --pin-chain: the chain on one CPU, the rest on the others
  registry.cpp    # the run registry entry and the DDS domain lock
  members.cpp     # the members and their Status
  swaps.cpp       # live swap requests
  faults.cpp      # fault policies, death and stall attribution
  summary.cpp     # the distributed run's summary.json keys
  secure.cpp      # DDS Security: the run's CA, identities, governance and permissions
  distributed.cpp
  bench.cpp
)
target_include_directories(scole_distributed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scole_distributed PUBLIC scole_sim scole_lockstep PRIVATE scole_paths OpenSSL::Crypto)

add_library(scole_cli STATIC commands.cpp)
target_include_directories(scole_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scole_cli PUBLIC scole_sim PRIVATE scole_distributed scole_paths nlohmann_json::nlohmann_json)

add_executable(scole scole_main.cpp)
target_link_libraries(scole PRIVATE scole_cli scole_distributed scole_paths CLI11::CLI11)
add_dependencies(scole scole-plant scole-sensors scole-controller scole-maneuver scole-actuators)

# scole-ring: a member of the bare DDS ring `scole bench` measures as the transport's floor
# (vendor APIs and the generated types only, none of the lockstep runtime).
add_executable(scole-ring ring_main.cpp)
target_link_libraries(scole-ring PRIVATE scole_dds scole_idl_cyclone scole_idl_fastdds nlohmann_json::nlohmann_json)
add_dependencies(scole scole-ring)
