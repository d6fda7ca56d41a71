# DDS transport tests. Every test case uses its own DDS domain (150..199, listed below), its
# own topic and run_id, and a ctest timeout of at most 60 s.
#   150-153  dds_probe_roundtrip_test     one process: cyclone/fastdds writer x reader
#   154      dds_config_test
#   160-163  dds_probe_multiprocess_test  writer and reader processes (dds_probe_peer)
#   (none)   dds_generated_types_test, dds.idl_final_only

set(scole_dds_test_env "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
set(scole_dds_test_properties TIMEOUT 60 ENVIRONMENT "${scole_dds_test_env}")

add_test(NAME dds.idl_final_only
  COMMAND ${CMAKE_COMMAND} -DIDL_FILE=${SCOLE_SOURCE_DIR}/idl/scole.idl
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_idl_final.cmake)
set_tests_properties(dds.idl_final_only PROPERTIES TIMEOUT 60)

# This test checks the generated bindings themselves, so it sees vendor headers.
add_executable(dds_generated_types_test generated_types_test.cpp generated_types_cyclone_test.cpp)
target_link_libraries(dds_generated_types_test PRIVATE scole_idl_cyclone scole_idl_fastdds
                      GTest::gtest_main)
gtest_discover_tests(dds_generated_types_test TEST_PREFIX "dds." PROPERTIES TIMEOUT 60)

# This test inspects a Fast DDS QoS, so it sees the vendor RAII header; application code never.
add_executable(dds_config_test config_test.cpp)
target_link_libraries(dds_config_test PRIVATE scole_dds scole_idl_fastdds GTest::gtest_main)
gtest_discover_tests(dds_config_test TEST_PREFIX "dds." NO_PRETTY_VALUES
  PROPERTIES ${scole_dds_test_properties})

add_executable(dds_probe_roundtrip_test probe_roundtrip_test.cpp)
target_link_libraries(dds_probe_roundtrip_test PRIVATE scole_dds GTest::gtest_main)
gtest_discover_tests(dds_probe_roundtrip_test TEST_PREFIX "dds." NO_PRETTY_VALUES
  PROPERTIES ${scole_dds_test_properties})

add_executable(dds_probe_peer probe_peer_main.cpp)
target_link_libraries(dds_probe_peer PRIVATE scole_dds CLI11::CLI11)

add_executable(dds_probe_multiprocess_test probe_multiprocess_test.cpp)
target_link_libraries(dds_probe_multiprocess_test PRIVATE GTest::gtest_main)
target_compile_definitions(dds_probe_multiprocess_test
  PRIVATE SCOLE_DDS_PROBE_PEER="$<TARGET_FILE:dds_probe_peer>")
add_dependencies(dds_probe_multiprocess_test dds_probe_peer)
gtest_discover_tests(dds_probe_multiprocess_test TEST_PREFIX "dds." NO_PRETTY_VALUES
  PROPERTIES ${scole_dds_test_properties})
