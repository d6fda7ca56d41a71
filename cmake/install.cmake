# The install step and the CMake package: `cmake --install build --prefix P` puts the programs
# in P/bin, the data (scenarios, models, DDS configurations, the IDL) in P/share/scole, the
# libraries in P/lib, their headers in P/include/scole and the package in P/lib/cmake/scole, so
# that another project builds a component with find_package(scole) (examples/).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The build tree's data directory: build/share/scole links to the source tree's data, so a
# program finds it the same way built or installed (common/paths/paths.hpp).
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/scole)
foreach(d scenarios models config idl)
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${d} ${CMAKE_BINARY_DIR}/share/scole/${d} SYMBOLIC)
endforeach()

set(scole_sdk_libraries
  scole_includes scole_paths scole_proof scole_toml scole_idl_samples scole_idl_cyclone scole_idl_fastdds
  scole_dds scole_lockstep scole_plant scole_dynamics scole_plant_samples scole_plant_node
  scole_actuators scole_actuator_samples scole_actuators_node scole_sensors
  scole_sensors_node scole_controllers scole_controller_node scole_maneuver
  scole_maneuver_node scole_scenario)

install(TARGETS scole scole-plant scole-sensors scole-actuators scole-controller scole-maneuver
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${scole_sdk_libraries} EXPORT scoleTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Installed headers keep the source layout under include/scole, the one include root: an
# installed header includes "scenario/setup.hpp" as the sources do. Every folder of an SDK
# library installs its headers, and the headers they include (common/text).
foreach(d plant sensors actuators controllers maneuver scenario nodes common)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/${d}/ DESTINATION include/scole/${d}
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(DIRECTORY ${CMAKE_BINARY_DIR}/gen/idl/ DESTINATION include/scole/idl
        FILES_MATCHING PATTERN "samples.hpp")
foreach(d scenarios models config)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/${d}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/scole/${d})
endforeach()
install(FILES ${CMAKE_SOURCE_DIR}/idl/scole.idl DESTINATION ${CMAKE_INSTALL_DATADIR}/scole/idl)

install(EXPORT scoleTargets NAMESPACE scole:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/scole)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/scoleConfig.cmake.in
  ${CMAKE_BINARY_DIR}/scoleConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/scole
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/scoleConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/scoleConfig.cmake ${CMAKE_BINARY_DIR}/scoleConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/scole)
