// The topics each member of a run writes and reads, from its node's ports: every node the run
// may start (plant, sensors, maneuver, actuators, every controller instance, standbys
// included) is built on an in-process bus, and what its participant wrote and read is its
// secure::Access, the permissions its DDS Security identity gets (security/secure.hpp).
#pragma once

#include <map>
#include <string>

#include "scenario/setup.hpp"
#include "security/secure.hpp"

namespace scole {

std::map<std::string, secure::Access> member_ports(const RunSetup& setup);

}  // namespace scole
