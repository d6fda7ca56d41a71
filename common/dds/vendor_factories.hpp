// Internal: one factory per vendor, each defined in that vendor's .cpp. make_participant()
// dispatches to them; application code calls make_participant().
#pragma once

#include <cstdint>
#include <memory>

#include "dds/transport.hpp"

namespace scole::dds {

std::unique_ptr<Participant> make_cyclone_participant(std::uint32_t domain_id);
std::unique_ptr<Participant> make_fastdds_participant(std::uint32_t domain_id);

}  // namespace scole::dds
