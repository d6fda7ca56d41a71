add_executable(bench_laws bench_laws.cpp)
target_link_libraries(bench_laws PRIVATE scole_run benchmark::benchmark)
target_compile_definitions(bench_laws PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
