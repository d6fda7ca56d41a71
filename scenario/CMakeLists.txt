# scenario: the scenario file, the run's setup (FE model and modes, maneuver, actuator and sensor
# specs, the design model) and the controller roster. No DDS: every node and the orchestrator
# build their parts from it.
add_library(scole_scenario STATIC
  scenario.cpp
  roster.cpp
  setup.cpp
  scenario_edit.cpp  # a dotted key set in a scenario's text (sweeps, Python)
)
target_link_libraries(scole_scenario
  PUBLIC scole_plant scole_actuators scole_sensors scole_controllers scole_maneuver scole_toml
         nlohmann_json::nlohmann_json PRIVATE scole_paths)
