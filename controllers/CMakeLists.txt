# controllers: natural control, pole allocation, modal filters, UDC (no DDS). The controller
# node is in nodes/controller.
add_library(scole_controllers STATIC
  control_laws.cpp
  modal_estimation.cpp
  laws.cpp
)
target_link_libraries(scole_controllers PUBLIC scole_includes)
target_link_libraries(scole_controllers PUBLIC Eigen3::Eigen)
