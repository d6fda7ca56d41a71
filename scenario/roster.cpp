#include "scenario/roster.hpp"

#include <algorithm>
#include <stdexcept>

#include "controllers/laws.hpp"

namespace scole {

namespace {

class ZeroController : public Controller {
 public:
  explicit ZeroController(int n) : n_(n) {}
  std::string name() const override { return "none"; }
  Eigen::VectorXd command(long long, const Eigen::VectorXd&) override {
    return Eigen::VectorXd::Zero(n_);
  }

 private:
  int n_;
};
}  // namespace

std::unique_ptr<Controller> make_controller(const DesignModel& d, const ControllerSettings& c) {
  if (c.type == "none")
    return std::make_unique<ZeroController>(static_cast<int>(d.actuators.size()));
  if (c.type == "external")
    throw std::invalid_argument(
        "law type 'external' is computed by a process of its own: run it distributed, with the "
        "process started by [[launch]] or joining the run (docs/components.md)");
  ControllerParams p;
  p.type = c.type;
  p.numbers = c.numbers;
  p.words = c.words;
  p.key = c.key;
  return make_law(d, p);
}

std::vector<ControllerInstance> instances_of(const Scenario& sc, int def) {
  const ControllerDef& d = sc.controllers.at(static_cast<size_t>(def));
  std::vector<ControllerInstance> out;
  if (d.per_node) {
    for (int a : d.actuators)
      out.push_back({d.name + "." + sc.actuators[static_cast<size_t>(a)].name, def, {a}, true});
  } else {
    out.push_back({d.name, def, d.actuators, false});
  }
  return out;
}

std::vector<ControllerInstance> all_instances(const Scenario& sc) {
  std::vector<ControllerInstance> out;
  for (size_t i = 0; i < sc.controllers.size(); ++i)
    for (auto& c : instances_of(sc, static_cast<int>(i))) out.push_back(std::move(c));
  return out;
}

ControllerInstance find_instance(const Scenario& sc, const std::string& name) {
  for (auto& c : all_instances(sc))
    if (c.name == name) return c;
  throw std::invalid_argument("no controller process '" + name + "' in the scenario");
}

std::vector<int> startup_defs(const Scenario& sc) {
  std::vector<int> out;
  for (size_t i = 0; i < sc.controllers.size(); ++i) {
    const auto& d = sc.controllers[i];
    bool on = d.active || d.shadow || d.name == sc.faults.fallback;
    for (const auto& s : sc.swaps) on = on || s.to == d.name;
    if (on) out.push_back(static_cast<int>(i));
  }
  return out;
}

std::vector<ControllerInstance> startup_instances(const Scenario& sc) {
  std::vector<ControllerInstance> out;
  for (int d : startup_defs(sc))
    for (auto& c : instances_of(sc, d)) out.push_back(std::move(c));
  return out;
}

std::vector<int> node_channels(const DesignModel& d, int a) {
  std::vector<int> all(d.sensors.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const auto ch = collocated_channels(sub_design(d, all, {a}));
  return {ch[0][0], ch[0][1], ch[0][2]};
}

Roster::Roster(const Scenario& sc) : sc_(&sc) {
  for (size_t i = 0; i < sc.swaps.size(); ++i) {
    SwapEntry e = sc.swaps[i];
    const std::string why = check(e);
    if (!why.empty())
      throw std::invalid_argument(sc.source_path + ": 'swap[" + std::to_string(i) + "]' (step " +
                                  std::to_string(e.step) + ", to \"" + e.to + "\"): " + why);
    add(e);
  }
}

std::string Roster::check(SwapEntry& e) const {
  const Scenario& sc = *sc_;
  const int to = controller_index(sc, e.to);
  std::string names, keys;  // and the keys the names come from
  for (const auto& d : sc.controllers) {
    names += (names.empty() ? "" : ", ") + d.name;
    keys += (keys.empty() ? "" : ", ") + d.law.key + ".name";
  }
  names += "; from " + keys;
  if (to < 0) return "'to': unknown controller '" + e.to + "' (the scenario has: " + names + ")";
  if (e.step < 1 || e.step >= sc.steps)
    return "step " + std::to_string(e.step) + " is outside the run (1 to " +
           std::to_string(sc.steps - 1) +
           ") (its steps: --steps or 'scenario.duration_s' / "
           "'scenario.dt_s')";
  if (!swaps_.empty() && e.step < swaps_.back().step)
    return "step " + std::to_string(e.step) + " is before the last swap (step " +
           std::to_string(swaps_.back().step) + ")";
  if (active(to, e.step))
    return "'" + e.to + "' is already active at step " + std::to_string(e.step);
  const auto& want = sc.controllers[static_cast<size_t>(to)].actuators;
  if (e.from.empty()) {
    for (int d : active_defs(e.step))
      if (sc.controllers[static_cast<size_t>(d)].actuators == want)
        e.from = sc.controllers[static_cast<size_t>(d)].name;
    if (e.from.empty())
      return "no active controller drives exactly the actuators of '" + e.to + "'";
    return "";
  }
  const int from = controller_index(sc, e.from);
  if (from < 0)
    return "'from': unknown controller '" + e.from + "' (the scenario has: " + names + ")";
  if (!active(from, e.step))
    return "'" + e.from + "' is not active at step " + std::to_string(e.step);
  if (sc.controllers[static_cast<size_t>(from)].actuators != want)
    return "'" + e.to + "' does not drive the same actuators as '" + e.from + "'";
  return "";
}

void Roster::add(const SwapEntry& e) { swaps_.push_back(e); }

void Roster::set(const std::vector<std::int64_t>& step, const std::vector<std::string>& from,
                 const std::vector<std::string>& to) {
  if (step.size() != from.size() || step.size() != to.size())
    throw std::invalid_argument("swap list: inconsistent lengths");
  if (step.size() < swaps_.size())
    throw std::invalid_argument("swap list: shorter than the one already known");
  for (size_t i = 0; i < swaps_.size(); ++i)
    if (swaps_[i].step != step[i] || swaps_[i].from != from[i] || swaps_[i].to != to[i])
      throw std::invalid_argument("swap list: changes a swap already known (step " +
                                  std::to_string(step[i]) + ")");
  for (size_t i = swaps_.size(); i < step.size(); ++i) {
    SwapEntry e{step[i], from[i], to[i], ""};
    const std::string why = check(e);
    if (!why.empty()) throw std::invalid_argument("swap list: " + why);
    add(e);
  }
}

bool Roster::active(int def, long long k) const {
  const Scenario& sc = *sc_;
  bool on = sc.controllers.at(static_cast<size_t>(def)).active;
  const std::string& name = sc.controllers[static_cast<size_t>(def)].name;
  for (const auto& s : swaps_) {
    if (s.step > k) break;
    if (s.from == name) on = false;
    if (s.to == name) on = true;
  }
  return on;
}

bool Roster::active_from(int def, long long k) const {
  if (active(def, k)) return true;
  const std::string& name = sc_->controllers.at(static_cast<size_t>(def)).name;
  for (const auto& s : swaps_)
    if (s.step > k && s.to == name) return true;
  return false;
}

bool Roster::retires_after(int def, long long k) const {
  const std::string& name = sc_->controllers.at(static_cast<size_t>(def)).name;
  for (const auto& s : swaps_)
    if (s.step > k && s.from == name) return true;
  return false;
}

std::vector<int> Roster::active_defs(long long k) const {
  std::vector<int> out;
  for (size_t i = 0; i < sc_->controllers.size(); ++i)
    if (active(static_cast<int>(i), k)) out.push_back(static_cast<int>(i));
  return out;
}

std::vector<int> Roster::ever_active() const {
  std::vector<int> out;
  for (size_t i = 0; i < sc_->controllers.size(); ++i) {
    bool on = sc_->controllers[i].active;
    for (const auto& s : swaps_) on = on || s.to == sc_->controllers[i].name;
    if (on) out.push_back(static_cast<int>(i));
  }
  return out;
}

bool is_external(const ControllerDef& def) { return def.law.type == "external"; }

InstanceLaw make_instance_law(const DesignModel& d, const Scenario& sc,
                              const ControllerInstance& inst, const LawFactory& make) {
  const ControllerDef& def = sc.controllers.at(static_cast<size_t>(inst.def));
  InstanceLaw out;
  out.inst = inst;
  std::vector<int> all(d.sensors.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  try {
    if (inst.per_node) {
      // Eq. 64 needs only the node's own displacement, velocity and acceleration.
      out.sensors = node_channels(d, inst.actuators.at(0));
    } else {
      out.sensors = all;
    }
    // [controller]'s law is Scenario::controller (callers may adjust it after parsing).
    const ControllerSettings& law = inst.def == 0 ? sc.controller : def.law;
    const DesignModel sub = sub_design(d, out.sensors, inst.actuators);
    out.law = make ? make(sub, law) : make_controller(sub, law);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("controller '" + inst.name + "': " + e.what());
  }
  return out;
}

void check_controllers(const Scenario& sc, const DesignModel& d) {
  for (size_t i = 0; i < sc.controllers.size(); ++i) {
    if (is_external(sc.controllers[i])) continue;
    for (const auto& inst : instances_of(sc, static_cast<int>(i))) {
      try {
        make_instance_law(d, sc, inst);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(sc.source_path + ": " + e.what());
      }
    }
  }
}

void scatter(const ControllerInstance& inst, const double* values, Eigen::VectorXd& fb) {
  for (size_t i = 0; i < inst.actuators.size(); ++i) fb(inst.actuators[i]) = values[i];
}

nlohmann::json swaps_json(const std::vector<SwapEntry>& swaps) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& s : swaps)
    j.push_back({{"step", s.step}, {"from", s.from}, {"to", s.to}, {"how", s.how}});
  return j;
}

}  // namespace scole
