# idl: the one IDL catalogue of every sample type and its generated bindings.
#
# Two static libraries, generated at build time into the build tree (never the source tree):
#   scole_idl_cyclone  Cyclone DDS C types + topic descriptors (idlc, compiled as C)
#   scole_idl_fastdds  Fast DDS C++ types + TopicDataTypes     (fastddsgen, never -typeobject)
#
# Both expose one include root; headers are reached by vendor-qualified paths, because both
# generators name their header after the IDL file:
#   #include "idl/cyclone/scole.h"            C struct scole_Probe, scole_Probe_desc
#   #include "idl/fastdds/scole.h"            C++ class scole::Probe
#   #include "idl/fastdds/scolePubSubTypes.h" C++ class scole::ProbePubSubType
# The generated files include their siblings with "..." so they find their own directory first;
# Cyclone's and Fast DDS's headers can be included in one translation unit.
#
# Adding a sample type: edit scole.idl. Adding an IDL file: append it to SCOLE_IDL_FILES.
#
# idlc_generate() from CycloneDDS's package is not used: it always writes into
# CMAKE_CURRENT_BINARY_DIR (where its scole.h would sit beside no vendor prefix) and returns an
# INTERFACE library whose .c files are compiled again into every consumer.

set(SCOLE_IDL_FILES scole.idl)

find_program(SCOLE_IDLC_EXECUTABLE idlc REQUIRED)
find_program(SCOLE_FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

set(scole_idl_include_root ${CMAKE_BINARY_DIR}/gen)
set(scole_idl_cyclone_dir ${scole_idl_include_root}/idl/cyclone)
set(scole_idl_fastdds_dir ${scole_idl_include_root}/idl/fastdds)
file(MAKE_DIRECTORY ${scole_idl_cyclone_dir} ${scole_idl_fastdds_dir})

set(scole_idl_cyclone_sources "")
set(scole_idl_fastdds_sources "")
foreach(idl_file IN LISTS SCOLE_IDL_FILES)
  get_filename_component(idl_abs ${idl_file} ABSOLUTE)
  get_filename_component(idl_name ${idl_file} NAME_WE)

  set(cy_out ${scole_idl_cyclone_dir}/${idl_name}.c ${scole_idl_cyclone_dir}/${idl_name}.h)
  add_custom_command(
    OUTPUT ${cy_out}
    COMMAND ${SCOLE_IDLC_EXECUTABLE} -l c -x final -o ${scole_idl_cyclone_dir} ${idl_abs}
    DEPENDS ${idl_abs}
    COMMENT "idlc (Cyclone DDS C): ${idl_file}"
    VERBATIM)
  list(APPEND scole_idl_cyclone_sources ${cy_out})

  # Never pass -typeobject: Cyclone then drops the Fast DDS endpoints.
  set(fd_out
      ${scole_idl_fastdds_dir}/${idl_name}.cxx
      ${scole_idl_fastdds_dir}/${idl_name}.h
      ${scole_idl_fastdds_dir}/${idl_name}PubSubTypes.cxx
      ${scole_idl_fastdds_dir}/${idl_name}PubSubTypes.h)
  add_custom_command(
    OUTPUT ${fd_out}
    COMMAND ${SCOLE_FASTDDSGEN_EXECUTABLE} -replace -d ${scole_idl_fastdds_dir} ${idl_abs}
    DEPENDS ${idl_abs}
    COMMENT "fastddsgen (Fast DDS C++): ${idl_file}"
    VERBATIM)
  list(APPEND scole_idl_fastdds_sources ${fd_out})
endforeach()

add_library(scole_idl_cyclone STATIC ${scole_idl_cyclone_sources})
set_target_properties(scole_idl_cyclone PROPERTIES LINKER_LANGUAGE C POSITION_INDEPENDENT_CODE ON)
target_include_directories(scole_idl_cyclone PUBLIC $<BUILD_INTERFACE:${scole_idl_include_root}> $<INSTALL_INTERFACE:include/scole>)
target_link_libraries(scole_idl_cyclone PUBLIC CycloneDDS::ddsc)
# Generated code is not ours to fix: no warnings from it.
target_compile_options(scole_idl_cyclone PRIVATE -w)

add_library(scole_idl_fastdds STATIC ${scole_idl_fastdds_sources})
set_target_properties(scole_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(scole_idl_fastdds PUBLIC $<BUILD_INTERFACE:${scole_idl_include_root}> $<INSTALL_INTERFACE:include/scole>)
target_link_libraries(scole_idl_fastdds PUBLIC fastrtps fastcdr)
target_compile_options(scole_idl_fastdds PRIVATE -w)

# scole_idl_samples: the facade's sample structs and both vendors' conversions, generated from
# the same IDL by gen_samples.py (Python standard library only) into the build tree:
#   #include "idl/samples.hpp"                    structs, key_of, fields, SCOLE_DDS_SAMPLE_TYPES
#   #include "idl/cyclone_traits.hpp"   scole::dds::cyclone::Traits<T>
#   #include "idl/fastdds_traits.hpp"   scole::dds::fastdds::Traits<T>
# An IDL construct the generator does not support fails the build with "scole.idl:LINE: ...".
# Only samples.hpp is for application code (through common/dds/transport.hpp); the traits are for
# scole_dds's vendor .cpp files.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(SCOLE_GEN_SAMPLES ${CMAKE_CURRENT_SOURCE_DIR}/gen_samples.py CACHE INTERNAL "")
set(SCOLE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "")
set(scole_samples_root ${CMAKE_BINARY_DIR}/gen)
set(scole_samples_out
    ${scole_samples_root}/idl/samples.hpp
    ${scole_samples_root}/idl/cyclone_traits.hpp
    ${scole_samples_root}/idl/fastdds_traits.hpp)
get_filename_component(scole_samples_idl scole.idl ABSOLUTE)
add_custom_command(
  OUTPUT ${scole_samples_out}
  COMMAND Python3::Interpreter ${SCOLE_GEN_SAMPLES} --idl ${scole_samples_idl}
          --out-dir ${scole_samples_root}
  DEPENDS ${scole_samples_idl} ${SCOLE_GEN_SAMPLES}
  COMMENT "gen_samples.py (facade sample structs and traits): scole.idl"
  VERBATIM)
add_custom_target(scole_idl_samples_generate DEPENDS ${scole_samples_out})
add_library(scole_idl_samples INTERFACE)
target_include_directories(scole_idl_samples INTERFACE $<BUILD_INTERFACE:${scole_samples_root}> $<INSTALL_INTERFACE:include/scole>)
add_dependencies(scole_idl_samples scole_idl_samples_generate)
