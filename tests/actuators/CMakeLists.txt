add_executable(test_actuator actuator_test.cpp)
target_link_libraries(test_actuator PRIVATE scole_actuators GTest::gtest_main)
gtest_discover_tests(test_actuator TEST_PREFIX "actuator.")
