# scole_paths: where a program finds scenarios/, models/ and config/ (no path compiled in).
add_library(scole_paths STATIC paths.cpp)
target_link_libraries(scole_paths PUBLIC scole_includes)
# The installed data directory, tried last: a program built outside the tree (examples/) finds
# the installed scenarios and configurations without SCOLE_DATA_DIR.
include(GNUInstallDirs)
target_compile_definitions(scole_paths PRIVATE
  SCOLE_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/scole")
