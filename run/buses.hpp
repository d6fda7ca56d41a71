// In-process buses (dds::Vendor::InProcess domains) for the runs a process makes in memory: the
// in-process run, a replay, the security set-up's port survey.
#pragma once

#include <cstdint>
#include <string>

#include "common/lockstep/lockstep.hpp"

namespace scole {

// A bus no other caller in this process gets: numbered above the DDS domain range, never
// reused, so runs in one process never see each other.
std::uint32_t new_inprocess_bus();

// The options every node of such a run starts from: a new in-process bus, the scenario file,
// the run's id and its steps.
lockstep::ProcessOptions inprocess_options(const std::string& scenario_path,
                                           const std::string& run_id, long long steps);

}  // namespace scole
