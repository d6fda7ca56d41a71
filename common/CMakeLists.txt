# common: code every process shares.
add_subdirectory(paths)
add_subdirectory(proof)
add_subdirectory(dds)
add_subdirectory(lockstep)

# scole_toml: the generic TOML reader (keys with their file and path in every error) that the
# model file and the scenario file are read with.
add_library(scole_toml INTERFACE)
target_link_libraries(scole_toml INTERFACE scole_includes tomlplusplus::tomlplusplus)
