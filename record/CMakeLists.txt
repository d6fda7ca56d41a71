# record: what a run keeps (record.csv, record.h5, the digest, the metrics and summary.json),
# in process and distributed alike. No DDS.
add_library(scole_record STATIC
  record.cpp
  hdf5_record.cpp # record.h5: one dataset per quantity, chunked, flushed per block
)
target_link_libraries(scole_record PUBLIC scole_scenario nlohmann_json::nlohmann_json
                      PRIVATE OpenSSL::Crypto)
target_compile_definitions(scole_record PRIVATE SCOLE_VERSION="${PROJECT_VERSION}")
if(HDF5_FOUND)
  target_compile_definitions(scole_record PRIVATE SCOLE_HAVE_HDF5)
  target_link_libraries(scole_record PRIVATE hdf5::hdf5)
endif()
