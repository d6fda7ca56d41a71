// In-process buses (dds::Vendor::InProcess domains) for the runs a process makes in memory: the
// in-process run, a replay, the security set-up's port survey.
#pragma once

#include <cstdint>

namespace scole {

// A bus no other caller in this process gets: numbered above the DDS domain range, never
// reused, so runs in one process never see each other.
std::uint32_t new_inprocess_bus();

}  // namespace scole
