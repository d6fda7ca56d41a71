# Benchmarks print numbers; they are not tests and never fail on a slow machine.
foreach(sub plant dynamics controllers dds)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
