add_executable(test_plant_fem fem_test.cpp)
target_link_libraries(test_plant_fem PRIVATE scole_plant GTest::gtest_main)
gtest_discover_tests(test_plant_fem PROPERTIES TIMEOUT 120)

add_executable(test_plant_model model_test.cpp)
target_link_libraries(test_plant_model PRIVATE scole_plant GTest::gtest_main)
target_compile_definitions(test_plant_model PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_plant_model PROPERTIES TIMEOUT 300)

add_executable(test_plant_modes modes_test.cpp)
target_link_libraries(test_plant_modes PRIVATE scole_plant GTest::gtest_main)
target_compile_definitions(test_plant_modes PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_plant_modes PROPERTIES TIMEOUT 300)

add_executable(test_dynamics dynamics_test.cpp)
target_link_libraries(test_dynamics PRIVATE scole_run GTest::gtest_main)
target_compile_definitions(test_dynamics PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_dynamics PROPERTIES TIMEOUT 300)

add_executable(test_runner runner_test.cpp)
target_link_libraries(test_runner PRIVATE scole_run GTest::gtest_main)
target_compile_definitions(test_runner PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_runner PROPERTIES TIMEOUT 300)
