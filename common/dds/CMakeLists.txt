# scole_dds: the DDS transport facade (dds/transport.hpp, dds/config.hpp) over Cyclone DDS,
# Fast DDS and an in-process bus. Application code includes only those two headers and never
# sees a vendor type; cyclone_entities.hpp and fastdds_entities.hpp are the vendor RAII
# wrappers, cyclone_wire.hpp the member conversions, for this library's own .cpp files.
add_library(scole_dds STATIC
  config.cpp
  cyclone_transport.cpp
  fastdds_transport.cpp
  inprocess_transport.cpp
  transport.cpp)
target_link_libraries(scole_dds PUBLIC scole_includes)
# The sample structs are generated from the IDL (idl/CMakeLists.txt) and reach application code
# through dds/transport.hpp; the vendor libraries stay private: their headers never do.
target_link_libraries(scole_dds PUBLIC scole_idl_samples PRIVATE scole_idl_cyclone scole_idl_fastdds)
target_link_libraries(scole_dds PRIVATE scole_paths)
# Cyclone's builtin DDS Security plugins (Debian ships them in libddsc0debian/, off the
# loader's path): their directory, for the participant's dds.sec.*.library.path properties.
find_library(SCOLE_CYCLONE_SECURITY_AUTH dds_security_auth
  PATH_SUFFIXES libddsc0debian ${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian)
if(SCOLE_CYCLONE_SECURITY_AUTH)
  get_filename_component(SCOLE_CYCLONE_SECURITY_DIR ${SCOLE_CYCLONE_SECURITY_AUTH} DIRECTORY)
else()
  set(SCOLE_CYCLONE_SECURITY_DIR /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian)
endif()
target_compile_definitions(scole_dds PRIVATE SCOLE_CYCLONE_SECURITY_DIR="${SCOLE_CYCLONE_SECURITY_DIR}")
