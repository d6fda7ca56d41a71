# Figures, the results page and the replay of a record.
add_executable(test_paper paper_test.cpp)
target_link_libraries(test_paper PRIVATE scole_analysis GTest::gtest_main)
target_compile_definitions(test_paper PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_paper PROPERTIES TIMEOUT 300)

add_test(NAME paper.plots COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.sh $<TARGET_FILE:scole>)
set_tests_properties(paper.plots PROPERTIES TIMEOUT 120 ENVIRONMENT "SCOLE_SCENARIOS=${SCOLE_SOURCE_DIR}/scenarios")

add_executable(test_figures figures_test.cpp)
target_link_libraries(test_figures PRIVATE scole_analysis GTest::gtest_main)
target_compile_definitions(test_figures PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_figures PROPERTIES TIMEOUT 300 TEST_PREFIX "paper.")

# scole replay: the library (recorded controllers identical, another gain's first difference)
# and the command line (exit codes, truncated and corrupt records).
add_executable(replay_test replay_test.cpp)
target_link_libraries(replay_test PRIVATE scole_analysis GTest::gtest_main)
gtest_discover_tests(replay_test TEST_PREFIX "records.replay." NO_PRETTY_VALUES PROPERTIES TIMEOUT 300)
add_test(NAME records.replay_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_cli_test.sh $<TARGET_FILE:scole>)
set_tests_properties(records.replay_cli PROPERTIES TIMEOUT 200)
