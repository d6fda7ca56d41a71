#include "run/ports.hpp"

#include <memory>

#include "common/lockstep/lockstep.hpp"
#include "common/lockstep/node.hpp"
#include "nodes/actuators/actuators_node.hpp"
#include "nodes/controller/controller_node.hpp"
#include "nodes/maneuver/maneuver_node.hpp"
#include "nodes/plant/plant_node.hpp"
#include "nodes/sensors/sensors_node.hpp"
#include "run/buses.hpp"
#include "scenario/roster.hpp"

namespace scole {

std::map<std::string, secure::Access> member_ports(const RunSetup& setup) {
  const std::shared_ptr<const RunSetup> s(&setup, [](const RunSetup*) {});
  const lockstep::ProcessOptions base =
      inprocess_options(setup.sc.source_path, setup.sc.name + "-ports", setup.sc.steps);
  std::map<std::string, secure::Access> out;
  auto take = [&](const std::string& component, const std::string& name, auto make) {
    lockstep::ProcessOptions o = base;
    o.component = component;
    o.name = name;
    lockstep::NodeContext ctx(o);
    const auto node = make(ctx);
    secure::Access& a = out[name];
    a.publish = ctx.participant.dds().topics_written();
    a.subscribe = ctx.participant.dds().topics_read();
  };
  take("plant", "plant", [&](auto& c) { return std::make_unique<PlantNode>(c, s); });
  take("sensors", "sensors", [&](auto& c) { return std::make_unique<SensorsNode>(c, s); });
  for (const auto& inst : all_instances(setup.sc))
    take("controller", inst.name,
         [&](auto& c) { return std::make_unique<ControllerNode>(c, setup.sc); });
  take("maneuver", "maneuver", [&](auto& c) { return std::make_unique<ManeuverNode>(c, s); });
  take("actuators", "actuators", [&](auto& c) { return std::make_unique<ActuatorsNode>(c, s); });
  return out;
}

}  // namespace scole
