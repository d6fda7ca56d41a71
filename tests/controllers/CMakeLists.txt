# One gtest executable per source; ctest names are "<prefix>.<Suite>.<Test>".
add_executable(test_maneuver test_maneuver.cpp)
target_link_libraries(test_maneuver PRIVATE scole_controllers GTest::gtest_main)
gtest_discover_tests(test_maneuver TEST_PREFIX "maneuver.")
