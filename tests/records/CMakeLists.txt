# Records in HDF5 beside CSV, real-time pacing and sweeps: in-process runs (one process each).
add_executable(records_test records_test.cpp)
target_link_libraries(records_test PRIVATE scole_sim GTest::gtest_main)
if(HDF5_FOUND)
  target_compile_definitions(records_test PRIVATE SCOLE_HAVE_HDF5)
  target_link_libraries(records_test PRIVATE hdf5::hdf5)
endif()
gtest_discover_tests(records_test TEST_PREFIX "records." NO_PRETTY_VALUES PROPERTIES TIMEOUT 120)

# scole replay: the library (recorded controllers identical, another gain's first difference)
# and the command line (exit codes, truncated and corrupt records).
add_executable(replay_test replay_test.cpp)
target_link_libraries(replay_test PRIVATE scole_sim GTest::gtest_main)
gtest_discover_tests(replay_test TEST_PREFIX "records.replay." NO_PRETTY_VALUES PROPERTIES TIMEOUT 300)
add_test(NAME records.replay_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_cli.sh $<TARGET_FILE:scole>)
set_tests_properties(records.replay_cli PROPERTIES TIMEOUT 200)

# A sweep through a single-node Slurm (slurmctld, slurmd, munge) started on this machine:
# the same digests as the local run. Skipped (77) only if the daemons cannot start here.
add_test(NAME records.slurm_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep.sh $<TARGET_FILE:scole> ${SCOLE_SOURCE_DIR})
set_tests_properties(records.slurm_sweep PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
