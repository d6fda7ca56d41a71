// What a distributed run adds to summary.json beside the record's own keys: plant, controller,
// transport, rejected, run_id, dds_domain, lockstep_s, steps_per_s, grant_window, swaps,
// swaps_refused, controller_faults, shadow_rows, refused_by (the input samples of outsiders or of
// the wrong member that the nodes (their last Status) and the orchestrator's readers refused,
// by participant) and processes (component, pid, vendor,
// peak_rss_kb, cpu_s, exit), the orchestrator first. peak_rss_kb is wait4's ru_maxrss, which
// Linux keeps across exec: a process that stays smaller than the orchestrator was when it
// forked it reports that size (its own peak since exec is in its cost file: lockstep/cost.hpp).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "common/dds/transport.hpp"
#include "run/members.hpp"
#include "scenario/roster.hpp"

namespace scole::distributed {

struct SummaryInputs {
  const Scenario& sc;
  const StatusBoard& status;
  const Members& members;
  const Roster& roster;
  const std::map<std::string, dds::Vendor>& vendors;
  std::string transport;  // --dds
  std::string run_id;
  int domain = 0;
  double lockstep_s = 0;
  long long recorded = -1;
  long long grant_window = 0;
  nlohmann::json swaps_refused;
  nlohmann::json controller_faults;
  long long shadow_rows = 0;
  const Identities* ids = nullptr;  // rejected_by: what the orchestrator's readers refused
};

nlohmann::json summary_extra(const SummaryInputs& in);

}  // namespace scole::distributed
