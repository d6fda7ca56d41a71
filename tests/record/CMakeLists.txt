# Records in HDF5 beside CSV, real-time pacing and sweeps: in-process runs (one process each).
add_executable(records_test records_test.cpp)
target_link_libraries(records_test PRIVATE scole_campaigns GTest::gtest_main)
if(HDF5_FOUND)
  target_compile_definitions(records_test PRIVATE SCOLE_HAVE_HDF5)
  target_link_libraries(records_test PRIVATE hdf5::hdf5)
endif()
gtest_discover_tests(records_test TEST_PREFIX "records." NO_PRETTY_VALUES PROPERTIES TIMEOUT 120)
