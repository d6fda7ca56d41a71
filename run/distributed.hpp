// The orchestrator of a distributed run: launches one process per component on this machine
// (fork/exec, PIDs kept), waits for discovery and the ready handshake, grants steps ahead,
// records the run as an observer of PlantState and ActuatorForce (RecordComponent: the same
// record.csv and summary.json as run_inprocess; rows written in batches of at most 20 ms),
// detects a component that dies (waitpid), loses its liveliness lease (stopped, or dead on
// another host) or stalls (step deadline), and ends every process it started. The maneuver
// process runs ahead of the chain up to the grant: its death is reported once the chain has
// used what it wrote, at the step the actuators wait for.
//
//   out  scole/grant           StepGrant       to every component
//   in   scole/status          Status          membership, ready, done, failure, rejected
//   in   scole/plant_state     PlantState      recorded
//   in   scole/actuator_force  ActuatorForce   recorded
//   in   scole/shadow_command  Command         shadow commands, recorded in shadow.csv
//   in   scole/swap_request    SwapRequest     from scole swap
//   out  scole/swap_reply      SwapReply       refused, scheduled (step), done
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "common/dds/transport.hpp"
#include "run/inprocess.hpp"
#include "scenario/setup.hpp"

namespace scole::distributed {

struct Options {
  std::string scenario_path;
  std::string out_dir;  // empty: no files
  bool record_dofs = true;
  RecordFormat record = RecordFormat::Csv;  // record.csv, record.h5 or both
  double realtime = 0;                      // > 0: grants no faster than wall time x this
  long long steps = -1;                     // override of the scenario's steps (-1: its own)
  std::string dds = "cyclone";              // cyclone, fastdds or mixed
  std::string dds_profile = "loopback";     // DDS XML profile in config/ (dds/config.hpp)
  int domain = -1;                          // -1: the first free of 100..149 (a lock file each)
  long long grant_window = 64;              // steps granted ahead of the record (bounds
                                            // every writer's unacknowledged history)
  double step_deadline_s = 2.0;             // no step recorded for this long: the run stalled
  int record_batch = 8;                     // steps of a recorded output a member sends the
                                            // recorder at once (lockstep/record_batch.hpp)
  int record_batch_us = 2000;               // pause before taking more samples while the grants
                                            // are more than a quarter window ahead (0: never);
                                            // 2000 rather than 300: a third fewer recorder CPU
                                            // and wake-ups a step (docs/performance.md)
  double startup_timeout_s = 30.0;          // discovery and ready handshake
  bool progress = false;                    // a progress bar on stderr (only if it is a tty)
  std::string bin_dir;                      // where scole-<component> are; empty: beside scole
  std::string run_id;                       // empty: <scenario>-<pid>-<ms>
  double swap_startup_timeout_s = 10;       // a swapped-in controller must be ready in this time
  bool announce = false;                    // print the run id and domain on stderr
  double lease_s = 0;                       // every member's liveliness lease (0.1..60 s);
                                            // 0: the scenario's faults.lease_s (1 s)
  std::string secure;                       // DDS Security: none, sign or encrypt (secure.hpp);
                                            // empty: the scenario's (scenario.secure)
  int pin_chain = -1;                       // the CPU of the chain's processes, the rest on the
                                            // others (affinity.hpp); -1: none
};

// Where running orchestrators register (<dir>/<run_id>.json: domain, vendor, pid): the user's
// private run directory (run_registry_dir(), common/paths/paths.hpp), the path alone.
std::string registry_dir();

// The vendor of each kind of component (and "orchestrator") for --dds cyclone|fastdds|mixed;
// mixed puts the orchestrator and the kinds not marked mixed_on_fastdds in the table
// (nodes/components.hpp: plant, sensors) on Cyclone DDS, the others (controller, maneuver,
// actuators) on Fast DDS.
// Throws std::invalid_argument naming a wrong value.
std::map<std::string, dds::Vendor> vendors_for(const std::string& dds);

// scole swap: asks a running orchestrator to swap a controller in.
struct SwapRequestOptions {
  std::string run_id;      // empty: the only run in the registry
  std::string to;          // the scenario's controller name
  long long at_step = -1;  // earliest takeover step; -1: the next one possible
  int domain = -1;         // -1: from the registry
  std::string dds = "cyclone";
  std::string dds_profile;  // empty: from the registry (else loopback)
  double timeout_s = 60;    // give up waiting for the reply after this
  bool wait_done = true;    // wait for the takeover, not only for the schedule
  std::string key_file;     // the run's swap key (its registry entry's swap_key); empty: the
                            // entry's, from this host's registry
};
// The request proves its owner with the run's swap key; a reply counts only with the
// orchestrator's proof (replies_unproven: those that had none).
// Returns {run_id, state: "refused" | "scheduled" | "done" | "no reply", step, from, to,
// reason, scheduled_after_s, done_after_s, replies_unproven}; throws std::invalid_argument naming a
// run that is not found or an ambiguous choice.
nlohmann::json request_swap(const SwapRequestOptions& o);

// Runs the scenario distributed. Returns summary.json's content (failure null on success);
// throws std::invalid_argument on a bad scenario or option before anything starts.
nlohmann::json run_distributed(const Options& o);

}  // namespace scole::distributed
