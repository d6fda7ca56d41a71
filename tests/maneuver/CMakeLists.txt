add_executable(test_maneuver maneuver_test.cpp)
target_link_libraries(test_maneuver PRIVATE scole_maneuver GTest::gtest_main)
gtest_discover_tests(test_maneuver TEST_PREFIX "maneuver.")
