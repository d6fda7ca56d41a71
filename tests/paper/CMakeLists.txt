add_executable(test_paper test_paper.cpp)
target_link_libraries(test_paper PRIVATE scole_sim GTest::gtest_main)
target_compile_definitions(test_paper PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_paper PROPERTIES TIMEOUT 300)

add_test(NAME paper.plots COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.sh $<TARGET_FILE:scole>)
set_tests_properties(paper.plots PROPERTIES TIMEOUT 120 ENVIRONMENT "SCOLE_SCENARIOS=${SCOLE_SOURCE_DIR}/scenarios")

add_executable(test_figures test_figures.cpp)
target_link_libraries(test_figures PRIVATE scole_sim GTest::gtest_main)
target_compile_definitions(test_figures PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_figures PROPERTIES TIMEOUT 300 TEST_PREFIX "paper.")
