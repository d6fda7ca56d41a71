# Multi-process tests of the distributed run: `scole run` starts the component processes.
# Every test uses its own DDS domain (200..230, listed in distributed_test.cpp), a ctest
# timeout, and kills every process it started by PID.
add_executable(orchestrator_distributed_test distributed_test.cpp)
target_link_libraries(orchestrator_distributed_test PRIVATE nlohmann_json::nlohmann_json
                      GTest::gtest_main)
target_compile_definitions(orchestrator_distributed_test PRIVATE
  SCOLE_EXE="$<TARGET_FILE:scole>" SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
add_dependencies(orchestrator_distributed_test scole)
# RUN_SERIAL: each test runs five or six processes on this 2-core machine; the fault tests
# time a 2 s step deadline against the components' 0.5 s waiting reports, which another
# multi-process test running beside them can delay.
gtest_discover_tests(orchestrator_distributed_test TEST_PREFIX "distributed." NO_PRETTY_VALUES
  PROPERTIES TIMEOUT 90 RUN_SERIAL TRUE ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")

add_executable(orchestrator_inbox_test inbox_test.cpp)
target_link_libraries(orchestrator_inbox_test PRIVATE scole_lockstep GTest::gtest_main)
gtest_discover_tests(orchestrator_inbox_test TEST_PREFIX "lockstep." PROPERTIES TIMEOUT 30)
