# scole_lockstep: the lock-stepped participant every component process shares (grants,
# status and ready handshake, validated inboxes). Depends on the DDS facade only.
add_library(scole_lockstep STATIC lockstep.cpp)
target_include_directories(scole_lockstep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(scole_lockstep PUBLIC scole_dds)
