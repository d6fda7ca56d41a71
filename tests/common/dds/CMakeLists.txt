# DDS transport tests. Every test case uses its own DDS domain (150..199, listed below), its
# own topic and run_id, and a ctest timeout of at most 60 s.
#   150-153  dds_probe_roundtrip_test     one process: cyclone/fastdds writer x reader
#            (179 its in-process case)
#   154      dds_config_test
#   155-159  dds_sample_roundtrip_test    every sample type, every vendor pairing
#   160-163  dds_probe_multiprocess_test  writer and reader processes (dds_probe_peer)
#   170-178  dds_inprocess_transport_test the in-process bus (no network)
#   (none)   dds_generated_types_test, dds.idl_final_only, dds.gen_samples_*

set(scole_dds_test_env "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
set(scole_dds_test_properties TIMEOUT 60 ENVIRONMENT "${scole_dds_test_env}")

add_test(NAME dds.idl_final_only
  COMMAND ${CMAKE_COMMAND} -DIDL_FILE=${SCOLE_SOURCE_DIR}/idl/scole.idl
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_idl_final.cmake)
set_tests_properties(dds.idl_final_only PROPERTIES TIMEOUT 60)

# idl/gen_samples.py: unsupported IDL fails with FILE:LINE, and a member added to the IDL
# reaches the mirror struct and both vendors' traits.
set(scole_gen_samples_args -DPYTHON=${SCOLE_PYTHON_EXECUTABLE} -DGENERATOR=${SCOLE_GEN_SAMPLES})
add_test(NAME dds.gen_samples_rejects_unsupported_idl
  COMMAND ${CMAKE_COMMAND} -DMODE=reject ${scole_gen_samples_args}
          -DIDL_DIR=${CMAKE_CURRENT_SOURCE_DIR}/unsupported_idl
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/gen_samples_reject
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_gen_samples.cmake)
add_test(NAME dds.gen_samples_added_member_reaches_every_output
  COMMAND ${CMAKE_COMMAND} -DMODE=add_field ${scole_gen_samples_args}
          -DIDL_FILE=${SCOLE_SOURCE_DIR}/idl/scole.idl
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/gen_samples_add_field
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_gen_samples.cmake)
set_tests_properties(dds.gen_samples_rejects_unsupported_idl
  dds.gen_samples_added_member_reaches_every_output PROPERTIES TIMEOUT 60)

# This test checks the generated bindings themselves, so it sees vendor headers.
add_executable(dds_generated_types_test generated_types_test.cpp generated_types_cyclone_test.cpp)
target_link_libraries(dds_generated_types_test PRIVATE scole_idl_cyclone scole_idl_fastdds
                      GTest::gtest_main)
gtest_discover_tests(dds_generated_types_test TEST_PREFIX "dds." PROPERTIES TIMEOUT 60)

# This test inspects a Fast DDS QoS, so it sees the vendor RAII header; application code never.
add_executable(dds_config_test config_test.cpp)
target_link_libraries(dds_config_test PRIVATE scole_dds scole_lockstep scole_idl_fastdds GTest::gtest_main)
gtest_discover_tests(dds_config_test TEST_PREFIX "dds." NO_PRETTY_VALUES
  PROPERTIES ${scole_dds_test_properties})

add_executable(dds_probe_roundtrip_test probe_roundtrip_test.cpp)
target_link_libraries(dds_probe_roundtrip_test PRIVATE scole_dds GTest::gtest_main)
gtest_discover_tests(dds_probe_roundtrip_test TEST_PREFIX "dds." NO_PRETTY_VALUES
  PROPERTIES ${scole_dds_test_properties})

add_executable(dds_sample_roundtrip_test sample_roundtrip_test.cpp)
target_link_libraries(dds_sample_roundtrip_test PRIVATE scole_dds GTest::gtest_main)
gtest_discover_tests(dds_sample_roundtrip_test TEST_PREFIX "dds." NO_PRETTY_VALUES
  PROPERTIES ${scole_dds_test_properties})

add_executable(dds_inprocess_transport_test inprocess_transport_test.cpp)
target_link_libraries(dds_inprocess_transport_test PRIVATE scole_dds GTest::gtest_main Threads::Threads)
gtest_discover_tests(dds_inprocess_transport_test TEST_PREFIX "dds." PROPERTIES TIMEOUT 60)

add_executable(dds_probe_peer probe_peer_main.cpp)
target_link_libraries(dds_probe_peer PRIVATE scole_dds CLI11::CLI11)

add_executable(dds_probe_multiprocess_test probe_multiprocess_test.cpp)
target_link_libraries(dds_probe_multiprocess_test PRIVATE GTest::gtest_main)
target_compile_definitions(dds_probe_multiprocess_test
  PRIVATE SCOLE_DDS_PROBE_PEER="$<TARGET_FILE:dds_probe_peer>")
add_dependencies(dds_probe_multiprocess_test dds_probe_peer)
gtest_discover_tests(dds_probe_multiprocess_test TEST_PREFIX "dds." NO_PRETTY_VALUES
  PROPERTIES ${scole_dds_test_properties})
