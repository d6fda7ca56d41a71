// The maneuver node: the open-loop maneuver command of every step (Sec. V's bang-bang,
// switched at samples), through the shuttle's moment actuators; zeros when the scenario has no
// sampled maneuver (the actuators wait for it at every step all the same).
//
//   out  scole/maneuver_command  ManeuverCommand(k)  actuators  [lbf, ft lbf] per actuator
//
// No input but the grants: it runs ahead of the chain up to the grant.
#pragma once

#include <memory>

#include "common/lockstep/node.hpp"
#include "scenario/setup.hpp"

namespace scole {

class ManeuverNode : public lockstep::Node {
 public:
  ManeuverNode(lockstep::NodeContext& c, std::shared_ptr<const RunSetup> setup = nullptr);
  lockstep::Step compute(long long k) override;

 private:
  std::shared_ptr<const RunSetup> s_;
  lockstep::Output<dds::ManeuverCommandSample>* out_;
  dds::ManeuverCommandSample m_;
};

}  // namespace scole
