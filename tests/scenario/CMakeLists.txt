# The controller roster, the controller keys of a scenario and in-process swaps (one process).
add_executable(scenario_roster_test roster_test.cpp)
target_link_libraries(scenario_roster_test PRIVATE scole_run GTest::gtest_main)
gtest_discover_tests(scenario_roster_test TEST_PREFIX "roster." NO_PRETTY_VALUES
  PROPERTIES TIMEOUT 60)
