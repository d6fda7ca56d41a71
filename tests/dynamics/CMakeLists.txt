add_executable(test_dynamics test_dynamics.cpp)
target_link_libraries(test_dynamics PRIVATE scole_sim GTest::gtest_main)
target_compile_definitions(test_dynamics PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_dynamics PROPERTIES TIMEOUT 300)

add_executable(test_runner test_runner.cpp)
target_link_libraries(test_runner PRIVATE scole_sim GTest::gtest_main)
target_compile_definitions(test_runner PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_runner PROPERTIES TIMEOUT 300)
