# The SDK: the installed tree, a component built outside it with find_package(scole), joined to
# a run and swapped in live (DDS domain 71, apart from the other multi-process tests').
add_test(NAME sdk.outside_controller_live_swap
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/outside_controller_test.sh ${CMAKE_BINARY_DIR}
          ${SCOLE_SOURCE_DIR} 71)
set_tests_properties(sdk.outside_controller_live_swap PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE)
