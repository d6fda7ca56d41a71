# analysis: what is read from runs: figures (gnuplot, without a shell), a run's report, the
# results page of Sec. VII (scole paper) and the replay of a record.
add_library(scole_analysis STATIC
  plot.cpp
  report.cpp
  paper.cpp
  model_modes.cpp  # a model file's modes (scole modes, Python)
  replay.cpp  # a recorded run's measurements fed to its controllers alone, compared
)
target_link_libraries(scole_analysis PUBLIC scole_run scole_record nlohmann_json::nlohmann_json)
