// The in-process run: the same nodes as a distributed run (plant, sensors, maneuver,
// actuators, every controller instance the run starts with) on the in-process bus, driven by
// the same node runtime and lockstep, on one thread. A conductor plays the orchestrator's
// part: it grants steps ahead of the record, records PlantState and ActuatorForce in step
// order (the same RecordComponent, so the same record.csv, summary.json and digest), watches
// the statuses for a failure, and finishes the run. Nothing reads the clock but wall_s.
#pragma once

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "record/record.hpp"
#include "scenario/roster.hpp"
#include "scenario/setup.hpp"

namespace scole {

struct RunOptions {
  std::string out_dir;          // record.csv and summary.json are written there
  bool record_dofs = true;      // every node DOF displacement in record.csv (time-lapse plots)
  long long grant_window = 64;  // steps granted ahead of the record
  int record_batch = 8;         // steps a recorded output's batch holds (record_batch.hpp)
  RecordFormat record = RecordFormat::Csv;  // record.csv, record.h5 or both
  bool measurements = true;
  double realtime = 0;  // > 0: steps granted no faster than wall time x realtime (pacing.hpp)  //
                        // record the measurements the controllers saw
  // Called with the run's recorder once the run is finished (before its summary is
  // returned): the Python bindings take the rows kept in memory from it.
  std::function<void(RecordComponent&)> on_recorder;  // called at the start (keep_rows)
  std::function<void(const RecordComponent&)> on_finish;
  // Laws of one's own for the scenario's controllers of type "external", by controller name
  // (the Python bindings' laws): without one, such a controller cannot run in process.
  std::map<std::string, LawFactory> external_laws;
};

// Runs the scenario in one process. Returns summary.json's content; throws
// std::invalid_argument on a law that cannot be built, std::runtime_error if the nodes stop
// without finishing (a node that waits for an input nobody writes).
nlohmann::json run_inprocess(const RunSetup& s, const RunOptions& opt);

}  // namespace scole
