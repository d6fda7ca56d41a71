# run: the conductor of a run. In process (the nodes on the in-process bus) and distributed (a
# process per member: launch, registry, members, grants and the record, swaps, faults, pacing,
# summary), over the DDS facade and the lock-stepped participant.
add_library(scole_run STATIC
  inprocess.cpp
  grants.cpp       # the grant window and the record (in process and distributed)
  pacing.cpp       # real-time pacing of the grants, lateness
  measurements.cpp # the measurements the controllers saw, for the record
  launch.cpp       # the run's child processes (spawn, reap, end) and the signal guard
  affinity.cpp     # --pin-chain: the chain on one CPU, the rest on the others
  registry.cpp     # the run registry entry and the DDS domain lock
  members.cpp      # the members and their Status
  swaps.cpp        # live swap requests
  faults.cpp       # fault policies, death and stall attribution
  summary.cpp      # the distributed run's summary.json keys
  ports.cpp        # the topics of each member: its DDS Security permissions
  distributed.cpp
)
target_link_libraries(scole_run
  PUBLIC scole_record scole_security scole_proof scole_lockstep scole_scenario scole_components
         nlohmann_json::nlohmann_json
  PRIVATE scole_paths)
