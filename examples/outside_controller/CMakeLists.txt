# A controller built outside the SCOLE tree, against an installed one:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<scole's install prefix> && cmake --build build
# It only does find_package(scole); its law (collocated PD on every actuator) is its own.
cmake_minimum_required(VERSION 3.25)
project(outside_controller LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# The same floating-point rules as the project's own nodes: no FMA contraction, no fast-math.
add_compile_options(-ffp-contract=off -fno-fast-math)

find_package(scole 0.1 REQUIRED)

add_executable(pd_controller pd_controller.cpp)
target_link_libraries(pd_controller PRIVATE scole::scole_controller_node)
