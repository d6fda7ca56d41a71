# scole bench: lockstep runs of each vendor beside bare rings measured in the same call.
add_library(scole_bench STATIC bench.cpp)
target_link_libraries(scole_bench PUBLIC scole_run PRIVATE scole_paths nlohmann_json::nlohmann_json)
