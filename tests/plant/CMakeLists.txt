add_executable(test_plant_fem test_fem.cpp)
target_link_libraries(test_plant_fem PRIVATE scole_plant GTest::gtest_main)
gtest_discover_tests(test_plant_fem PROPERTIES TIMEOUT 120)

add_executable(test_plant_model test_model.cpp)
target_link_libraries(test_plant_model PRIVATE scole_plant GTest::gtest_main)
target_compile_definitions(test_plant_model PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_plant_model PROPERTIES TIMEOUT 300)

add_executable(test_plant_modes test_modes.cpp)
target_link_libraries(test_plant_modes PRIVATE scole_plant GTest::gtest_main)
target_compile_definitions(test_plant_modes PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_plant_modes PROPERTIES TIMEOUT 300)
