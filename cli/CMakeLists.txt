# cli: the `scole` front end. scole_main.cpp parses the command line (CLI11) and dispatches;
# commands.cpp runs each subcommand from the libraries below.
add_library(scole_cli STATIC commands.cpp)
target_link_libraries(scole_cli PUBLIC scole_campaigns scole_analysis scole_bench scole_run
                      PRIVATE scole_paths nlohmann_json::nlohmann_json)

add_executable(scole scole_main.cpp)
target_link_libraries(scole PRIVATE scole_cli scole_paths CLI11::CLI11)
add_dependencies(scole scole-plant scole-sensors scole-controller scole-maneuver scole-actuators
                 scole-ring)
