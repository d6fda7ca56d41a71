# Multi-process tests of the distributed run: `scole run` starts the component processes.
# Every test uses its own DDS domain (200..227, 230 and 78, listed in distributed_test.cpp;
# 230: a record that cannot be written; 78: the cost files), a ctest
# timeout, and kills every process it started by PID.
add_executable(run_distributed_test distributed_test.cpp)
target_link_libraries(run_distributed_test PRIVATE nlohmann_json::nlohmann_json
                      GTest::gtest_main)
target_compile_definitions(run_distributed_test PRIVATE
  SCOLE_EXE="$<TARGET_FILE:scole>" SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
add_dependencies(run_distributed_test scole scole_bad_samples)
# Joins a run's domain and writes bad samples its components must reject (BadSamplesRejected).
add_executable(scole_bad_samples bad_samples_main.cpp)
target_link_libraries(scole_bad_samples PRIVATE scole_run)
target_compile_definitions(run_distributed_test PRIVATE
  BAD_SAMPLES_EXE="$<TARGET_FILE:scole_bad_samples>")
# RUN_SERIAL: each test runs five or six processes on this 2-core machine; the fault tests
# time a 2 s step deadline against the components' 0.5 s waiting reports, which another
# multi-process test running beside them can delay.
gtest_discover_tests(run_distributed_test TEST_PREFIX "distributed." NO_PRETTY_VALUES
  PROPERTIES TIMEOUT 90 RUN_SERIAL TRUE ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")

# Live swaps, refused swaps, restart and fallback after a controller is killed, per-node
# controller processes: `scole run` and `scole swap` as processes, each test with its own run
# registry. DDS domains (one per test, see swap_test.cpp), apart from scole run's own choice
# (100..149), the dds tests' (150..199) and the distributed and netns tests' (200..230):
#   60  live swap natural -> udc_nodes and its distributed replay
#   61  refused swaps           62  a swap target that never comes up
#   63  restart                 64  fallback
#   65  per-node UDC            66  centralized + per-node mix
#   67  shadow commands of a live swap's target before it takes over
#   68  a controller that joins the run by its id   69  12 per-node processes over Fast DDS
#   70  live swap there and back
add_executable(run_swap_test swap_test.cpp)
target_link_libraries(run_swap_test PRIVATE nlohmann_json::nlohmann_json
                      GTest::gtest_main)
target_compile_definitions(run_swap_test PRIVATE
  SCOLE_EXE="$<TARGET_FILE:scole>" SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
add_dependencies(run_swap_test scole)
gtest_discover_tests(run_swap_test TEST_PREFIX "swap." NO_PRETTY_VALUES
  PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")

# The run's files in the user's private registry (registry_test.cpp): in one process, on a
# registry folder of its own; no DDS (domain 57 is taken by number, never joined).
add_executable(run_registry_test registry_test.cpp)
target_link_libraries(run_registry_test PRIVATE scole_run scole_paths nlohmann_json::nlohmann_json
                      GTest::gtest_main)
gtest_discover_tests(run_registry_test TEST_PREFIX "registry." NO_PRETTY_VALUES
  PROPERTIES TIMEOUT 60)

add_subdirectory(pinned)
add_subdirectory(netns)

# A kind of component added from outside the table (toy/): in process and as its own process
# (scole-toy) over Cyclone DDS, domain 41.
add_executable(scole-toy toy/toy_main.cpp)
target_link_libraries(scole-toy PRIVATE scole_lockstep)
add_executable(run_toy_kind_test toy/toy_kind_test.cpp)
target_link_libraries(run_toy_kind_test PRIVATE scole_run GTest::gtest_main)
target_compile_definitions(run_toy_kind_test PRIVATE
  SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}" SCOLE_BIN_DIR="$<TARGET_FILE_DIR:scole-plant>"
  TOY_EXE="$<TARGET_FILE:scole-toy>")
add_dependencies(run_toy_kind_test scole-toy scole-plant scole-sensors scole-controller
                 scole-maneuver scole-actuators)
gtest_discover_tests(run_toy_kind_test TEST_PREFIX "run." NO_PRETTY_VALUES
  PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
