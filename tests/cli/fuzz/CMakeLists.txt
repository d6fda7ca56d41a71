# Bad input never passes: a seeded fuzz of every scenario key, model key and command-line option
# against the documented exit codes (fuzz_inputs.py; SCOLE_FUZZ_CASES for a longer run), and
# the outputs of a run whose disk fills up (a tmpfs the test mounts in a namespace of its own).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME fuzz.inputs
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_inputs.py
          --scole $<TARGET_FILE:scole> --data ${SCOLE_SOURCE_DIR} --workers 2)
set_tests_properties(fuzz.inputs PROPERTIES TIMEOUT 900 PROCESSORS 2)
add_test(NAME fuzz.disk_full
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/disk_full_test.sh $<TARGET_FILE:scole>
          ${SCOLE_SOURCE_DIR}/scenarios)
set_tests_properties(fuzz.disk_full PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
