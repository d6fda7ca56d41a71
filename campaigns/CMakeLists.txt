# campaigns: sweeps and Monte Carlo over a scenario's keys, in parallel here or as a Slurm job
# array.
add_library(scole_campaigns STATIC sweep.cpp)
target_link_libraries(scole_campaigns PUBLIC scole_analysis scole_run scole_record)
