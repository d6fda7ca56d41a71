# scole_dds: the DDS transport facade (dds/transport.hpp, dds/config.hpp) over Cyclone DDS and
# Fast DDS. Application code includes only those two headers and never sees a vendor type;
# cyclone_entities.hpp and fastdds_entities.hpp are the vendor RAII wrappers for this
# library's own .cpp files.
add_library(scole_dds STATIC
  config.cpp
  cyclone_transport.cpp
  fastdds_transport.cpp
  transport.cpp)
target_include_directories(scole_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# Vendor libraries stay private: their headers do not reach application code.
target_link_libraries(scole_dds PRIVATE scole_idl_cyclone scole_idl_fastdds)
target_compile_definitions(scole_dds PRIVATE SCOLE_CONFIG_DIR="${SCOLE_SOURCE_DIR}/config")
