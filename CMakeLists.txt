cmake_minimum_required(VERSION 3.25)
project(scole VERSION 0.1.0 LANGUAGES C CXX)

# Options (prefixed SCOLE_).
option(SCOLE_BUILD_TESTS "Build the ctest suite" ON)
option(SCOLE_BUILD_BENCH "Build the Google Benchmark executables" ON)
option(SCOLE_WERROR "Treat warnings as errors" OFF)
option(SCOLE_PYTHON "Build the Python package scole (pybind11-dev, python3-numpy)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The Python extension is a shared object made of the project's static libraries: they are
# compiled as position-independent code (the floating-point operations are the same).
# -fno-semantic-interposition keeps calls between the project's own functions direct, as in
# the position-independent executables the compiler makes by default.
if(SCOLE_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

# Bit reproducibility: no fast-math, no -march=native, no FMA contraction.
add_compile_options(-ffp-contract=off -fno-fast-math)
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)
if(SCOLE_WERROR)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()

# Every dependency comes from a Debian package and is found by its CMake config.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Spectra 1.0 REQUIRED)  # sparse shift-invert eigen-solver (fine meshes)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense sunnonlinsolfixedpoint)
find_package(CycloneDDS 0.10 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 of the record (digest)
# HDF5 records (scole run --record hdf5|both) when Debian's libhdf5-dev is there.
option(SCOLE_HDF5 "HDF5 records (libhdf5-dev)" ON)
if(SCOLE_HDF5)
  find_package(HDF5 COMPONENTS C)
endif()

set(SCOLE_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# One include root: every include is a path from the repository root ("scenario/setup.hpp"),
# and the same path under include/scole once installed. Every library links this.
add_library(scole_includes INTERFACE)
target_include_directories(scole_includes INTERFACE
  $<BUILD_INTERFACE:${SCOLE_SOURCE_DIR}> $<INSTALL_INTERFACE:include/scole>)

add_subdirectory(common)
add_subdirectory(idl)
add_subdirectory(scenario)
add_subdirectory(plant)
add_subdirectory(sensors)
add_subdirectory(actuators)
add_subdirectory(controllers)
add_subdirectory(maneuver)
add_subdirectory(nodes)
add_subdirectory(record)
add_subdirectory(security)
add_subdirectory(run)
add_subdirectory(analysis)
add_subdirectory(campaigns)
add_subdirectory(bench)
add_subdirectory(cli)
if(SCOLE_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

if(SCOLE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
