# scole-ring: a member of the bare DDS ring `scole bench` measures as the transport's floor
# (vendor APIs and the generated types only, none of the lockstep runtime).
add_executable(scole-ring ring_main.cpp)
target_link_libraries(scole-ring PRIVATE scole_dds scole_idl_cyclone scole_idl_fastdds
                      nlohmann_json::nlohmann_json)
