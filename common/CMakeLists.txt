# common: code every process shares.
add_subdirectory(dds)
add_subdirectory(lockstep)
