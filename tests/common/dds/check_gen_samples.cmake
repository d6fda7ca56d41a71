# Runs idl/gen_samples.py the way the build does and checks what it does with an IDL.
#   -DMODE=reject -DIDL_DIR=dir   every dir/*.idl must fail: a non-zero exit, no output and
#                                 the message "NAME.idl:LINE: MESSAGE" its first line names
#                                 as "// expect: LINE: MESSAGE"
#   -DMODE=add_field -DIDL_FILE=scole.idl
#                                 a member added to a copy of the IDL reaches the mirror struct
#                                 and both vendors' traits
# Common: -DPYTHON=... -DGENERATOR=.../gen_samples.py -DWORK_DIR=scratch folder
cmake_policy(VERSION 3.16)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

if(MODE STREQUAL "reject")
  file(GLOB idls ${IDL_DIR}/*.idl)
  list(LENGTH idls n)
  if(n EQUAL 0)
    message(FATAL_ERROR "no IDL under ${IDL_DIR}")
  endif()
  foreach(idl IN LISTS idls)
    get_filename_component(name ${idl} NAME)
    file(STRINGS ${idl} lines)
    list(GET lines 0 first)
    string(REGEX REPLACE "^// expect: " "" expect "${first}")
    string(REGEX MATCH "^([0-9]+): (.*)$" ok "${expect}")
    if(NOT ok)
      message(FATAL_ERROR "${name}: its first line must be '// expect: LINE: message'")
    endif()
    set(expected_line ${CMAKE_MATCH_1})
    set(expect "${CMAKE_MATCH_2}")
    execute_process(
      COMMAND ${PYTHON} ${GENERATOR} --idl ${idl} --out-dir ${WORK_DIR}/${name}
      RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
    if(rc EQUAL 0)
      message(FATAL_ERROR "${name}: the generator accepted it")
    endif()
    string(FIND "${err}" "${name}:${expected_line}: ${expect}" found)
    if(found EQUAL -1)
      message(FATAL_ERROR "${name}: expected '${name}:${expected_line}: ${expect}', got: ${err}")
    endif()
    if(EXISTS ${WORK_DIR}/${name}/idl/samples.hpp)
      message(FATAL_ERROR "${name}: the generator wrote output for a rejected IDL")
    endif()
    message(STATUS "${name}: rejected as expected: ${err}")
  endforeach()
elseif(MODE STREQUAL "add_field")
  file(READ ${IDL_FILE} idl)
  set(anchor "struct Probe {")
  string(FIND "${idl}" "${anchor}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "no '${anchor}' in ${IDL_FILE}")
  endif()
  string(REPLACE "${anchor}" "${anchor}\n    double added_in_test;  // [-] a member only this test adds"
         idl "${idl}")
  file(WRITE ${WORK_DIR}/scole.idl "${idl}")
  execute_process(
    COMMAND ${PYTHON} ${GENERATOR} --idl ${WORK_DIR}/scole.idl --out-dir ${WORK_DIR}/out
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the generator failed: ${err}")
  endif()
  set(gen ${WORK_DIR}/out/idl)
  foreach(pair
      "samples.hpp|double added_in_test = 0;  // [-] a member only this test adds"
      "samples.hpp|std::tie(s.added_in_test, s.run_id, s.step, s.values)"
      "cyclone_traits.hpp|w.added_in_test = s.added_in_test;"
      "cyclone_traits.hpp|s.added_in_test = w.added_in_test;"
      "fastdds_traits.hpp|w.added_in_test(s.added_in_test);"
      "fastdds_traits.hpp|s.added_in_test = w.added_in_test();")
    string(REPLACE "|" ";" pair "${pair}")
    list(GET pair 0 file)
    list(GET pair 1 text)
    file(READ ${gen}/${file} content)
    string(FIND "${content}" "${text}" found)
    if(found EQUAL -1)
      message(FATAL_ERROR "${file} lacks '${text}'")
    endif()
  endforeach()
else()
  message(FATAL_ERROR "MODE: got '${MODE}', expected reject or add_field")
endif()
