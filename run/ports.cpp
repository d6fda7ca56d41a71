#include "run/ports.hpp"

#include <memory>

#include "common/lockstep/lockstep.hpp"
#include "common/lockstep/node.hpp"
#include "nodes/components.hpp"
#include "run/buses.hpp"
#include "scenario/roster.hpp"

namespace scole {

// Builds each member's node on a bus of its own and reads the topics its ports use.
std::map<std::string, secure::Access> member_ports(const RunSetup& setup) {
  const std::shared_ptr<const RunSetup> s(&setup, [](const RunSetup*) {});
  const lockstep::ProcessOptions base =
      inprocess_options(setup.sc.source_path, setup.sc.name + "-ports", setup.sc.steps);
  std::map<std::string, secure::Access> out;
  auto take = [&](const ComponentKind& kind, const std::string& name) {
    lockstep::ProcessOptions o = base;
    o.component = kind.name;
    o.name = name;
    lockstep::NodeContext ctx(o);
    const auto node = kind.make({ctx, s});
    secure::Access& a = out[name];
    a.publish = ctx.participant.dds().topics_written();
    a.subscribe = ctx.participant.dds().topics_read();
  };
  for (const auto& kind : component_kinds())
    if (!kind.per_instance)
      take(kind, kind.name);
    else
      for (const auto& inst : all_instances(setup.sc)) take(kind, inst.name);
  return out;
}

}  // namespace scole
