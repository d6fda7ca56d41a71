# One gtest executable per source; ctest names are "<prefix>.<Suite>.<Test>".
add_executable(test_control_laws control_laws_test.cpp)
target_link_libraries(test_control_laws PRIVATE scole_controllers GTest::gtest_main)
gtest_discover_tests(test_control_laws TEST_PREFIX "control_laws.")
add_executable(test_modal_estimation modal_estimation_test.cpp)
target_link_libraries(test_modal_estimation PRIVATE scole_controllers GTest::gtest_main)
gtest_discover_tests(test_modal_estimation TEST_PREFIX "modal_estimation.")
