#include "inprocess.hpp"

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "actuators/actuator_samples.hpp"
#include "actuators/actuators_node.hpp"
#include "controllers/controller_node.hpp"
#include "controllers/maneuver_node.hpp"
#include "lockstep/node.hpp"
#include "plant/plant_node.hpp"
#include "plant/plant_samples.hpp"
#include "record.hpp"
#include "roster.hpp"
#include "sensors/sensors_node.hpp"

namespace scole {

namespace {

// Each in-process run has a bus of its own (domains above the DDS range, never reused within
// a process), so runs in one process never see each other.
std::uint32_t next_domain() {
  static std::atomic<std::uint32_t> next{1u << 20};
  return next++;
}

// The orchestrator's part in process: grants, record, failure, finish.
class Conductor {
 public:
  Conductor(const RunSetup& s, const lockstep::ProcessOptions& o, const RunOptions& opt)
      : s_(s), o_(o), window_(opt.grant_window),
        part_(dds::make_participant(dds::Vendor::InProcess, o.domain)),
        grant_(part_->make_writer<dds::StepGrantSample>(lockstep::kTopicGrant, {true})),
        status_(part_->make_reader<dds::StatusSample>(lockstep::kTopicStatus, {true})),
        states_(part_->make_reader<dds::PlantStateSample>(lockstep::kTopicPlantState)),
        forces_(part_->make_reader<dds::ActuatorForceSample>(lockstep::kTopicActuatorForce)),
        shadow_(part_->make_reader<dds::CommandSample>(lockstep::kTopicShadowCommand)),
        recorder_(s, opt.out_dir, opt.record_dofs) {
    if (window_ < 1) throw std::invalid_argument("grant window: expected >= 1");
  }
  void grant(long long step_max, bool finish) {
    dds::StepGrantSample g;
    g.run_id = o_.run_id;
    g.step_max = step_max;
    g.dt_ns = s_.sc.dt_ns;
    g.finish = finish;
    grant_->write(g);
    granted_ = step_max;
  }
  void begin() { grant(std::min(window_ - 1, s_.sc.steps - 1), false); }
  // Takes what the nodes wrote; records what is complete; grants further. Returns whether
  // anything happened.
  bool pump(std::size_t members) {
    bool any = take();
    const long long steps = s_.sc.steps;
    // PlantState(k) is recorded with the ActuatorStep(k - 1) that led to it.
    while (states_in_.count(next_) && (next_ == 0 || forces_in_.count(next_ - 1))) {
      const PlantOutput out = from_sample(states_in_.at(next_));
      if (next_ == 0) {
        recorder_.add(0, out, nullptr);
      } else {
        const ActuatorStep a = from_sample(forces_in_.at(next_ - 1));
        recorder_.add(next_, out, &a);
        forces_in_.erase(next_ - 1);
      }
      states_in_.erase(next_);
      ++next_;
      any = true;
    }
    if (finished_) return any;
    const long long want = std::min(next_ - 1 + window_, steps - 1);
    if (failure_.is_null() && want > granted_) {
      grant(want, false);
      any = true;
    }
    const bool all_done = done_.size() == members;
    if (!failure_.is_null() || (next_ > steps && all_done)) {
      grant(granted_, true);
      finished_ = true;
      any = true;
    }
    return any;
  }
  nlohmann::json finish(double wall_s, const nlohmann::json& extra) {
    return recorder_.finish(failure_, wall_s, extra);
  }
  const nlohmann::json& failure() const { return failure_; }
  std::string stall_report(const std::vector<lockstep::Runner*>& runners) const {
    std::string r = "in-process run stopped at step " + std::to_string(next_) + ":";
    for (const auto* x : runners)
      if (x->phase() == lockstep::Runner::Phase::Stepping)
        r += " " + const_cast<lockstep::Runner*>(x)->node().options().name + " waits at step " +
             std::to_string(x->step()) + ";";
    return r;
  }

 private:
  bool take() {
    bool any = false;
    buf_states_.clear();
    if (states_->take(buf_states_, std::chrono::nanoseconds(0)) > 0) any = true;
    for (auto& x : buf_states_) states_in_.emplace(x.step, std::move(x));
    buf_forces_.clear();
    if (forces_->take(buf_forces_, std::chrono::nanoseconds(0)) > 0) any = true;
    for (auto& x : buf_forces_) forces_in_.emplace(x.step, std::move(x));
    buf_shadow_.clear();
    shadow_->take(buf_shadow_, std::chrono::nanoseconds(0));  // in process: not recorded
    buf_status_.clear();
    if (status_->take(buf_status_, std::chrono::nanoseconds(0)) > 0) any = true;
    for (const auto& st : buf_status_) {
      if (st.state == lockstep::Failed && failure_.is_null())
        failure_ = {{"component", st.component}, {"step", st.step}, {"cause", st.text}};
      if (st.state == lockstep::Done || st.state == lockstep::Failed) done_[st.component] = true;
    }
    return any;
  }

  const RunSetup& s_;
  lockstep::ProcessOptions o_;
  long long window_;
  std::unique_ptr<dds::Participant> part_;
  std::unique_ptr<dds::Writer<dds::StepGrantSample>> grant_;
  std::unique_ptr<dds::Reader<dds::StatusSample>> status_;
  std::unique_ptr<dds::Reader<dds::PlantStateSample>> states_;
  std::unique_ptr<dds::Reader<dds::ActuatorForceSample>> forces_;
  std::unique_ptr<dds::Reader<dds::CommandSample>> shadow_;
  RecordComponent recorder_;
  std::vector<dds::PlantStateSample> buf_states_;
  std::vector<dds::ActuatorForceSample> buf_forces_;
  std::vector<dds::CommandSample> buf_shadow_;
  std::vector<dds::StatusSample> buf_status_;
  std::map<long long, dds::PlantStateSample> states_in_;
  std::map<long long, dds::ActuatorForceSample> forces_in_;
  std::map<std::string, bool> done_;
  long long next_ = 0, granted_ = -1;
  bool finished_ = false;
  nlohmann::json failure_ = nullptr;
};

}  // namespace

nlohmann::json run_inprocess(const RunSetup& s, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::shared_ptr<const RunSetup> setup(&s, [](const RunSetup*) {});
  lockstep::ProcessOptions base;
  base.scenario_path = s.sc.source_path;
  base.run_id = s.sc.name + "-inprocess";
  base.domain = next_domain();
  base.vendor = dds::Vendor::InProcess;
  base.steps = s.sc.steps;
  Conductor conductor(s, base, opt);

  auto context = [&](const std::string& component, const std::string& name) {
    lockstep::ProcessOptions o = base;
    o.component = component;
    o.name = name;
    return std::make_unique<lockstep::NodeContext>(o);
  };
  // Every endpoint exists before any node starts, so every match holds at once.
  std::vector<std::unique_ptr<lockstep::NodeContext>> contexts;
  std::vector<std::unique_ptr<lockstep::Node>> nodes;
  contexts.push_back(context("plant", "plant"));
  auto plant = std::make_unique<PlantNode>(*contexts.back(), setup);
  const PlantNode& plant_node = *plant;
  nodes.push_back(std::move(plant));
  contexts.push_back(context("sensors", "sensors"));
  nodes.push_back(std::make_unique<SensorsNode>(*contexts.back(), setup));
  const auto instances = startup_instances(s.sc);
  std::vector<ControllerNode*> controllers;        // null once retired
  for (const auto& inst : instances) {
    contexts.push_back(context("controller", inst.name));
    auto c = std::make_unique<ControllerNode>(*contexts.back(), s.sc);
    controllers.push_back(c.get());
    nodes.push_back(std::move(c));
  }
  std::vector<std::string> law_names(instances.size());
  contexts.push_back(context("maneuver", "maneuver"));
  nodes.push_back(std::make_unique<ManeuverNode>(*contexts.back(), setup));
  contexts.push_back(context("actuators", "actuators"));
  nodes.push_back(std::make_unique<ActuatorsNode>(*contexts.back(), setup));

  // Started in data-flow order: the plant publishes the design model the controllers need.
  std::vector<std::unique_ptr<lockstep::Runner>> runners;
  for (auto& n : nodes) runners.push_back(std::make_unique<lockstep::Runner>(*n));
  for (auto& r : runners) r->start(std::chrono::nanoseconds(0));
  for (size_t i = 0; i < instances.size(); ++i) law_names[i] = controllers[i]->ready_text();
  // Stepped with the plant last: one pass over the nodes is one step of the chain.
  std::vector<lockstep::Runner*> order;
  for (size_t i = 1; i < runners.size(); ++i) order.push_back(runners[i].get());
  order.push_back(runners[0].get());

  // A controller swapped out and later swapped in again gets a new node, as a distributed run
  // starts new processes for it: it joins at the step in flight and computes in shadow until
  // its swap.
  const Roster roster(s.sc);
  std::set<std::string> names;
  for (const auto& n : nodes) names.insert(n->options().name);
  auto restart_retired = [&] {
    for (size_t i = 0; i < controllers.size(); ++i) {
      ControllerNode* c = controllers[i];
      if (!c || c->retire_reason().empty()) continue;
      controllers[i] = nullptr;
      if (!roster.active_from(c->instance().def, c->fail_step() + 1)) continue;
      contexts.push_back(context("controller", c->options().name));
      auto fresh = std::make_unique<ControllerNode>(*contexts.back(), s.sc);
      controllers.push_back(fresh.get());
      nodes.push_back(std::move(fresh));
      runners.push_back(std::make_unique<lockstep::Runner>(*nodes.back()));
      runners.back()->start(std::chrono::nanoseconds(0));
      order.insert(order.end() - 2, runners.back().get());  // before the actuators and plant
    }
  };

  conductor.begin();
  for (;;) {
    bool progress = false;
    for (size_t i = 0; i < order.size(); ++i)
      progress = order[i]->pump(std::chrono::nanoseconds(0)) || progress;
    restart_retired();
    progress = conductor.pump(names.size()) || progress;
    bool all = true;
    for (auto* r : order) all = all && r->phase() == lockstep::Runner::Phase::Finished;
    if (all) break;
    if (!progress) throw std::runtime_error(conductor.stall_report(order));
  }

  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::string law_list;
  for (int def : roster.ever_active())
    for (size_t i = 0; i < instances.size(); ++i)
      if (instances[i].def == def) {
        law_list += (law_list.empty() ? "" : "; ") + law_names[i];
        if (instances[i].per_node) law_list += " per node";
        break;
      }
  const Plant& p = plant_node.component().plant();
  nlohmann::json extra;
  extra["plant"] = {{"order", s.sc.plant.order == PlantOrder::Full ? "full" : "quasi_modal"},
                    {"modes", p.n_modes()},
                    {"rhs_evaluations", p.rhs_evaluations()},
                    {"internal_steps", p.internal_steps()}};
  extra["controller"] = law_list;
  extra["transport"] = "inprocess";
  extra["swaps"] = swaps_json(roster.swaps());
  return conductor.finish(wall, extra);
}

}  // namespace scole
