add_executable(bench_modes bench_modes.cpp)
target_link_libraries(bench_modes PRIVATE scole_plant benchmark::benchmark)
target_compile_definitions(bench_modes PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")

add_executable(bench_mesh_scaling bench_mesh_scaling.cpp)
target_link_libraries(bench_mesh_scaling PRIVATE scole_plant)
target_compile_definitions(bench_mesh_scaling PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
