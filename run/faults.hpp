// Fault policies of a distributed run and the attribution of a failure.
//
// The first failure is kept: {component, step, cause}. A component that reports Failed, dies
// (waitpid) or stalls (no step recorded within the step deadline) fails the run, stated at the
// step it could not deliver. A controller that ends is handled by the scenario's policy
// (faults.controller): abort; restart (up to max_restarts, ready within restart_timeout_s);
// or fallback (the standby takes over at the step the dead one did not command, once the
// chain is held there). The maneuver process runs ahead of the chain; its death is stated
// as soon as it is found (waitpid, its lease, its writers unmatched), at the step in flight.
#pragma once

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "run/grants.hpp"
#include "run/launch.hpp"
#include "run/members.hpp"
#include "scenario/roster.hpp"

namespace scole::distributed {

// What the fault policies need of the run.
struct FaultContext {
  const Scenario& sc;
  Roster& roster;
  Members& members;
  StatusBoard& status;
  const Launcher& launcher;
  Processes& procs;
  Grants& grants;
  Record& record;
  double step_deadline_s;  // no step recorded for this long: the run stalled
};

class Faults {
 public:
  explicit Faults(FaultContext ctx);
  // Keeps the first failure only.
  void fail(const std::string& component, long long step, const std::string& cause);
  bool failed() const { return !failure_.is_null(); }
  const nlohmann::json& failure() const { return failure_; }
  const nlohmann::json& restarts() const { return restarts_; }  // summary controller_faults
  bool fallback_pending() const { return fallback_.has_value(); }

  // What the members reported: Failed; restarted controllers back (or not in time); the
  // fallback taking over once the chain is held.
  void check_reports();
  // Members that ended: a controller by the policy, any other fails the run.
  void check_deaths();
  // Members whose liveliness lease expired (stopped, hung, dead on another host, a joined
  // one): a local process still running is killed; then as check_deaths.
  void check_leases();
  // A stall: no step recorded within the deadline while nothing is held on purpose.
  void check_stall();

 private:
  bool holding() const;  // a fallback or a restart pending: the chain waits on purpose
  void controller_ended(Member& m, const std::string& cause);
  bool lost(Member& m, const std::string& cause, bool lease);
  bool restart(Member& m, const std::string& cause);
  bool fall_back(Member& m, const std::string& cause);
  void advance_fallback();
  std::string stalled_in_chain(long long P) const;

  struct Fallback {
    std::string from;
    std::chrono::steady_clock::time_point since;
  };
  FaultContext c_;
  std::chrono::steady_clock::duration deadline_;
  nlohmann::json failure_ = nullptr;
  nlohmann::json restarts_ = nlohmann::json::array();
  std::optional<Fallback> fallback_;
  std::map<std::string, std::chrono::steady_clock::time_point> lost_since_;  // lease_lost, local
};

}  // namespace scole::distributed
