add_library(scole_plant STATIC
  structure.cpp
  fem.cpp
  scole_model.cpp
  modes.cpp
  calibrate.cpp
)
target_include_directories(scole_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scole_plant PUBLIC Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(scole_plant PRIVATE SCOLE_SOURCE_DIR="${SCOLE_SOURCE_DIR}")
