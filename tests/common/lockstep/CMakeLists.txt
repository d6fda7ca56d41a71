# The lock-stepped participant and the node runtime (one process).
add_executable(lockstep_inbox_test inbox_test.cpp)
target_link_libraries(lockstep_inbox_test PRIVATE scole_lockstep GTest::gtest_main)
gtest_discover_tests(lockstep_inbox_test TEST_PREFIX "lockstep." PROPERTIES TIMEOUT 30)

add_executable(lockstep_process_options_test process_options_test.cpp)
target_link_libraries(lockstep_process_options_test
                      PRIVATE scole_lockstep nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(lockstep_process_options_test TEST_PREFIX "lockstep." PROPERTIES TIMEOUT 30)

add_executable(lockstep_record_batch_test record_batch_test.cpp)
target_link_libraries(lockstep_record_batch_test PRIVATE scole_lockstep GTest::gtest_main)
gtest_discover_tests(lockstep_record_batch_test TEST_PREFIX "lockstep." PROPERTIES TIMEOUT 30)
