add_executable(test_paper test_paper.cpp)
target_link_libraries(test_paper PRIVATE scole_sim GTest::gtest_main)
target_compile_definitions(test_paper PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
gtest_discover_tests(test_paper PROPERTIES TIMEOUT 300)
