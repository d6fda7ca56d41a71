add_executable(bench_laws bench_laws.cpp)
target_link_libraries(bench_laws PRIVATE scole_sim benchmark::benchmark)
target_compile_definitions(bench_laws PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
