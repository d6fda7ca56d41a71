include(GoogleTest)
# One folder per component under test; each defines its own gtest executables.
foreach(sub plant dynamics paper actuators sensors controllers dds orchestrator netns pinned sdk fuzz records python security)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
