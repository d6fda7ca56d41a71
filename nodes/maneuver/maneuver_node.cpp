#include "nodes/maneuver/maneuver_node.hpp"

#include "common/lockstep/eigen_copy.hpp"
#include "nodes/topics.hpp"

namespace scole {

ManeuverNode::ManeuverNode(lockstep::NodeContext& c, std::shared_ptr<const RunSetup> setup)
    : Node(c),
      s_(setup ? setup
               : load_setup(c.options.scenario_path, c.options.steps, SetupParts::Placement)) {
  set_run_steps(s_->sc.steps);
  out_ = output<dds::ManeuverCommandSample>(scole::kTopicManeuverCommand, 1);  // actuators
  m_.run_id = run_id();
}

lockstep::Step ManeuverNode::compute(long long k) {
  m_.step = k;
  m_.values = lockstep::vec(maneuver_command(*s_, k));
  out_->write(m_);
  return lockstep::Step::Next;
}

}  // namespace scole
