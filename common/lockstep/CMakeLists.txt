# scole_lockstep: the lock-stepped participant (grants, status and ready handshake, validated
# inboxes) and the node runtime (node.hpp: ports, compute(k), run_node) every component shares.
# Depends on the DDS facade only.
add_library(scole_lockstep STATIC lockstep.cpp node.cpp cost.cpp)
target_link_libraries(scole_lockstep PUBLIC scole_dds PRIVATE scole_paths scole_proof nlohmann_json::nlohmann_json)
