add_executable(bench_plant bench_plant.cpp)
target_link_libraries(bench_plant PRIVATE scole_run benchmark::benchmark)
target_compile_definitions(bench_plant PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
