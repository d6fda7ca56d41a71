add_executable(bench_modes bench_modes.cpp)
target_link_libraries(bench_modes PRIVATE scole_plant benchmark::benchmark)
target_compile_definitions(bench_modes PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
