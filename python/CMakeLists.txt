# The Python package `scole`: the extension scole._scole (pybind11, bindings.cpp) and the
# pure-Python API around it (scole/). The build tree's package is build/python/scole
# (PYTHONPATH=build/python); `cmake --install` puts it in SCOLE_PYTHON_INSTALL_DIR.
#
# Debian's interpreter (/usr/bin/python3) is the one pybind11-dev and python3-numpy serve; a
# python3 earlier on PATH (pyenv's, a virtualenv's) may have neither: -DPython_EXECUTABLE=...
# picks another.
include(GNUInstallDirs)
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.6 REQUIRED CONFIG)

set(scole_py_dir ${CMAKE_BINARY_DIR}/python/scole)
# NO_EXTRAS: no link-time optimization or stripping; the project's flags alone.
pybind11_add_module(scole_python MODULE NO_EXTRAS bindings.cpp)
set_target_properties(scole_python PROPERTIES OUTPUT_NAME _scole CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON LIBRARY_OUTPUT_DIRECTORY ${scole_py_dir})
target_link_libraries(scole_python PRIVATE scole_analysis scole_run scole_controller_node
                      scole_paths)
target_compile_definitions(scole_python PRIVATE SCOLE_VERSION="${PROJECT_VERSION}")

# The pure-Python modules, copied beside the extension; _paths.py says where the programs and
# the data are relative to the package, in the build tree and once installed.
set(scole_py_sources __init__.py laws.py)
set(scole_py_copies)
foreach(f IN LISTS scole_py_sources)
  add_custom_command(OUTPUT ${scole_py_dir}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/scole/${f} ${scole_py_dir}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scole/${f})
  list(APPEND scole_py_copies ${scole_py_dir}/${f})
endforeach()
add_custom_target(scole_python_sources ALL DEPENDS ${scole_py_copies})
add_dependencies(scole_python scole_python_sources)
set(SCOLE_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
    CACHE STRING "Where cmake --install puts the scole package (relative to the prefix)")
file(WRITE ${scole_py_dir}/_paths.py
  "# Written by CMake: the build tree's layout.\nBIN_DIR = '${CMAKE_BINARY_DIR}/bin'\n"
  "DATA_DIR = '${CMAKE_BINARY_DIR}/share/scole'\nPYTHON = '${Python_EXECUTABLE}'\n")
# Installed: relative to the package (prefix/<install dir>/scole -> prefix/bin, prefix/share).
file(RELATIVE_PATH scole_py_to_prefix /p/${SCOLE_PYTHON_INSTALL_DIR}/scole /p)
file(WRITE ${CMAKE_BINARY_DIR}/python/install/_paths.py
  "# Written by CMake: the installed layout, relative to this package.\nimport os as _os\n"
  "_prefix = _os.path.normpath(_os.path.join(_os.path.dirname(__file__), '${scole_py_to_prefix}'))\n"
  "BIN_DIR = _os.path.join(_prefix, '${CMAKE_INSTALL_BINDIR}')\n"
  "DATA_DIR = _os.path.join(_prefix, '${CMAKE_INSTALL_DATADIR}', 'scole')\n"
  "PYTHON = '${Python_EXECUTABLE}'\n")
install(TARGETS scole_python LIBRARY DESTINATION ${SCOLE_PYTHON_INSTALL_DIR}/scole)
foreach(f IN LISTS scole_py_sources)
  install(FILES scole/${f} DESTINATION ${SCOLE_PYTHON_INSTALL_DIR}/scole)
endforeach()
install(FILES ${CMAKE_BINARY_DIR}/python/install/_paths.py DESTINATION ${SCOLE_PYTHON_INSTALL_DIR}/scole)
set(SCOLE_PYTHON_EXECUTABLE_FOR_TESTS ${Python_EXECUTABLE} CACHE INTERNAL "")
