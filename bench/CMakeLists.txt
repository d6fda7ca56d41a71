# bench: the system benchmark behind `scole bench` (system/) and the bare DDS ring it measures
# as the transport's floor (ring/), always built; and the micro benchmarks (Google Benchmark)
# of the physics and the bus, built with SCOLE_BUILD_BENCH. Benchmarks print numbers; they are
# not tests and never fail on a slow machine.
add_subdirectory(system)
add_subdirectory(ring)
if(SCOLE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  foreach(sub plant dynamics controllers dds)
    add_subdirectory(${sub})
  endforeach()
endif()
