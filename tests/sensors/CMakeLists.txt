add_executable(test_sensor sensor_test.cpp)
target_link_libraries(test_sensor PRIVATE scole_sensors GTest::gtest_main)
gtest_discover_tests(test_sensor TEST_PREFIX "sensor.")
