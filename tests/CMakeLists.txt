include(GoogleTest)
# Tests include from the repository root too ("tests/common/dds/probe_pattern.hpp").
include_directories(${SCOLE_SOURCE_DIR})
# One folder per source folder (tests/X tests X/), each with its own test executables.
foreach(sub common plant sensors actuators controllers maneuver scenario record security run analysis campaigns cli python examples)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

# The sources stay as .clang-format formats them.
add_test(NAME format.clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_test.sh ${SCOLE_SOURCE_DIR})
set_tests_properties(format.clang_format PROPERTIES TIMEOUT 120)
