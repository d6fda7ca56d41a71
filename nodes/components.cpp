#include "nodes/components.hpp"

#include <cctype>
#include <stdexcept>

#include "nodes/actuators/actuators_node.hpp"
#include "nodes/controller/controller_node.hpp"
#include "nodes/maneuver/maneuver_node.hpp"
#include "nodes/plant/plant_node.hpp"
#include "nodes/sensors/sensors_node.hpp"

namespace scole {

namespace {

template <class N>
NodeFactory from_setup() {
  return [](const NodeBuild& b) { return std::make_unique<N>(b.ctx, b.setup); };
}

std::deque<ComponentKind>& table() {
  static std::deque<ComponentKind> kinds = [] {
    std::deque<ComponentKind> k;
    // name         factory                 per_instance  ahead  closes_loop  mixed_on_fastdds
    k.push_back({"plant", from_setup<PlantNode>(), false, false, true, false});
    k.push_back({"sensors", from_setup<SensorsNode>(), false, false, false, false});
    k.push_back({"controller",
                 [](const NodeBuild& b) -> std::unique_ptr<lockstep::Node> {
                   if (b.setup) return std::make_unique<ControllerNode>(b.ctx, b.setup->sc, b.law);
                   return std::make_unique<ControllerNode>(b.ctx, b.law);
                 },
                 true, false, false, true});
    k.push_back({"maneuver", from_setup<ManeuverNode>(), false, true, false, true});
    k.push_back({"actuators", from_setup<ActuatorsNode>(), false, false, false, true});
    return k;
  }();
  return kinds;
}

bool plain_name(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

}  // namespace

const std::deque<ComponentKind>& component_kinds() { return table(); }

std::size_t place_of(const ComponentKind& kind) {
  for (std::size_t i = 0; i < table().size(); ++i)
    if (&table()[i] == &kind) return i;
  throw std::logic_error("component kind '" + kind.name + "' is not in the table");
}

const ComponentKind& component_kind(const std::string& name) {
  for (const auto& k : table())
    if (k.name == name) return k;
  throw std::invalid_argument("unknown component kind '" + name + "'");
}

const ComponentKind& instance_kind() {
  for (const auto& k : table())
    if (k.per_instance) return k;
  throw std::logic_error("no component kind has one member per controller instance");
}

void add_component_kind(ComponentKind kind) {
  if (!plain_name(kind.name))
    throw std::invalid_argument("component kind '" + kind.name +
                                "': expected letters, digits, '_' or '-'");
  if (!kind.make) throw std::invalid_argument("component kind '" + kind.name + "': no factory");
  for (const auto& k : table()) {
    if (k.name == kind.name)
      throw std::invalid_argument("component kind '" + kind.name + "' exists already");
    if (k.per_instance && kind.per_instance)
      throw std::invalid_argument("component kind '" + kind.name + "': '" + k.name +
                                  "' has the controller instances already");
  }
  table().push_back(std::move(kind));
}

std::vector<std::string> component_names() {
  std::vector<std::string> out;
  for (const auto& k : table()) out.push_back(k.name);
  return out;
}

}  // namespace scole
