#include "run/inprocess.hpp"

#include <atomic>
#include <chrono>
#include <memory>
#include <set>
#include <thread>
#include <vector>

#include "common/lockstep/node.hpp"
#include "nodes/actuators/actuators_node.hpp"
#include "nodes/controller/controller_node.hpp"
#include "nodes/maneuver/maneuver_node.hpp"
#include "nodes/plant/plant_node.hpp"
#include "nodes/sensors/sensors_node.hpp"
#include "nodes/topics.hpp"
#include "record/record.hpp"
#include "run/buses.hpp"
#include "run/grants.hpp"
#include "run/measurements.hpp"
#include "run/pacing.hpp"
#include "scenario/roster.hpp"

namespace scole {

std::uint32_t new_inprocess_bus() {
  static std::atomic<std::uint32_t> next{1u << 20};
  return next++;
}

lockstep::ProcessOptions inprocess_options(const std::string& scenario_path,
                                           const std::string& run_id, long long steps) {
  lockstep::ProcessOptions base;
  base.scenario_path = scenario_path;
  base.run_id = run_id;
  base.domain = new_inprocess_bus();
  base.vendor = dds::Vendor::InProcess;
  base.steps = steps;
  base.writers = topic_writers();
  return base;
}

namespace {

// The orchestrator's part in process, with the distributed orchestrator's own Grants and
// Record: grants ahead of the record, the record in step order, failure, finish.
class Conductor {
 public:
  Conductor(const RunSetup& s, const lockstep::ProcessOptions& o, const RunOptions& opt)
      : s_(s),
        part_(dds::make_participant(dds::Vendor::InProcess, o.domain)),
        pacer_(opt.realtime, s.sc.dt_ns),
        status_(part_->make_reader<dds::StatusSample>(lockstep::kTopicStatus, {true})),
        recorder_(s, opt.out_dir, opt.record_dofs, opt.record),
        grants_(part_->make_writer<dds::StepGrantSample>(lockstep::kTopicGrant, {true}), o.run_id,
                s.sc.dt_ns, s.sc.steps - 1, checked_window(opt.grant_window)),
        record_(part_->make_reader<dds::RecordBatchSample>(scole::kTopicRecordPlantState),
                part_->make_reader<dds::RecordBatchSample>(scole::kTopicRecordActuatorForce),
                part_->make_reader<dds::CommandSample>(scole::kTopicShadowCommand), s.sc, s,
                recorder_, o.run_id, opt.out_dir, ids_) {
    grants_.set_swaps(Roster(s.sc));
    if (opt.measurements) measurements_ = std::make_unique<MeasurementTap>(*part_, s, o.run_id);
    if (measurements_) measurements_->bind(&ids_);
    if (opt.on_recorder) opt.on_recorder(recorder_);
  }
  // The node `name` writes from `id` (every node's participant is made here): the grants say
  // so, and the record takes only the samples of the member meant to write them.
  void member(const std::string& name, const dds::Source& id) {
    ids_.bind(name, id);
    if (grants_.set_members(ids_) && begun_) grants_.write();
  }
  void begin() {
    begun_ = true;
    if (pacer_.enabled()) {
      pacer_.start(Pacer::Clock::now());
      grants_.limit(0);
    }
    grants_.write();
  }
  // Paced and waiting for the next step's slot: sleeps until it begins (pacing, not a
  // synchronization: the grant that follows is what the nodes wait for). Whether it waited.
  bool wait_for_slot() {
    if (!pacer_.enabled() || finished_ || grants_.granted() >= grants_.last()) return false;
    std::this_thread::sleep_until(pacer_.slot_start(grants_.granted() + 1));
    return true;
  }
  // Takes what the nodes wrote; records what is complete; grants further; finishes the run
  // once every step is recorded and every member done, or one failed. Whether anything
  // happened.
  bool pump(std::size_t members) {
    const long long before = record_.recorded(), granted = grants_.granted();
    record_.drain(std::chrono::nanoseconds(0));
    record_.record_complete();
    bool any = record_.recorded() != before || take_status();
    if (measurements_) any = measurements_->drain(recorder_) || any;
    if (finished_) return any;
    if (pacer_.enabled()) {
      const auto now = Pacer::Clock::now();
      // Step k is complete once PlantState(k + 1) is recorded.
      if (record_.recorded() != before) pacer_.completed(record_.recorded() - 1, now);
      if (failure_.is_null())
        any = grants_.follow_paced(record_.recorded(), pacer_.grantable(now)) || any;
    } else if (failure_.is_null()) {
      grants_.follow(record_.recorded());
    }
    if (!failure_.is_null() || (record_.recorded() == s_.sc.steps && done_.size() == members)) {
      grants_.finish();
      finished_ = true;
    }
    return any || finished_ || grants_.granted() != granted;
  }
  nlohmann::json finish(double wall_s, nlohmann::json extra,
                        const std::function<void(const RecordComponent&)>& on_finish) {
    record_.write_shadow(s_.sc.steps, nullptr);
    extra["shadow_rows"] = record_.shadow_rows();
    if (pacer_.enabled()) extra["realtime"] = pacer_.summary();
    if (measurements_) {
      measurements_->drain(recorder_);
      extra["measurement_rows"] = measurements_->recorded() + 1;
    }
    nlohmann::json j = recorder_.finish(failure_, wall_s, extra);
    if (on_finish) on_finish(recorder_);
    return j;
  }
  std::string stall_report(const std::vector<lockstep::Runner*>& runners) const {
    std::string r =
        "in-process run stopped at step " + std::to_string(record_.recorded() + 1) + ":";
    for (auto* x : runners)
      if (x->phase() == lockstep::Runner::Phase::Stepping)
        r += " " + x->node().options().name + " waits at step " + std::to_string(x->step()) + ";";
    return r;
  }

 private:
  static long long checked_window(long long w) {
    if (w < 1) throw std::invalid_argument("grant window: expected >= 1");
    return w;
  }
  bool take_status() {
    buf_status_.clear();
    if (status_->take(buf_status_, std::chrono::nanoseconds(0)) == 0) return false;
    for (const auto& st : buf_status_) {
      if (st.state == lockstep::Failed && failure_.is_null())
        failure_ = {{"component", st.component}, {"step", st.step}, {"cause", st.text}};
      if (st.state == lockstep::Done || st.state == lockstep::Failed) done_.insert(st.component);
    }
    return true;
  }

  const RunSetup& s_;
  std::unique_ptr<dds::Participant> part_;
  distributed::Identities ids_;  // before the record, which refers to it
  bool begun_ = false;
  Pacer pacer_;
  std::unique_ptr<dds::Reader<dds::StatusSample>> status_;
  RecordComponent recorder_;
  distributed::Grants grants_;
  distributed::Record record_;
  std::unique_ptr<MeasurementTap> measurements_;
  std::vector<dds::StatusSample> buf_status_;
  std::set<std::string> done_;
  bool finished_ = false;
  nlohmann::json failure_ = nullptr;
};

}  // namespace

nlohmann::json run_inprocess(const RunSetup& s, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::shared_ptr<const RunSetup> setup(&s, [](const RunSetup*) {});
  lockstep::ProcessOptions base =
      inprocess_options(s.sc.source_path, s.sc.name + "-inprocess", s.sc.steps);
  base.grant_window = opt.grant_window;
  base.record_batch = lockstep::checked_record_batch(opt.record_batch, "--record-batch");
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
  std::vector<ControllerNode*> controllers;  // null once retired
  // The law of an external controller given by the caller (null: the project's laws).
  auto law_of = [&](int def) -> LawFactory {
    const ControllerDef& d = s.sc.controllers.at(static_cast<size_t>(def));
    auto it = opt.external_laws.find(d.name);
    return is_external(d) && it != opt.external_laws.end() ? it->second : nullptr;
  };
  for (const auto& inst : instances) {
    contexts.push_back(context("controller", inst.name));
    auto c = std::make_unique<ControllerNode>(*contexts.back(), s.sc, law_of(inst.def));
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
      auto fresh =
          std::make_unique<ControllerNode>(*contexts.back(), s.sc, law_of(c->instance().def));
      controllers.push_back(fresh.get());
      nodes.push_back(std::move(fresh));
      runners.push_back(std::make_unique<lockstep::Runner>(*nodes.back()));
      runners.back()->start(std::chrono::nanoseconds(0));
      conductor.member(contexts.back()->options.name, contexts.back()->participant.dds().id());
      order.insert(order.end() - 2, runners.back().get());  // before the actuators and plant
    }
  };

  for (const auto& c : contexts) conductor.member(c->options.name, c->participant.dds().id());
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
    if (!progress && !conductor.wait_for_slot())
      throw std::runtime_error(conductor.stall_report(order));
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
                    {"dof", p.dof()},
                    {"design_modes", s.sc.design_modes_or_plant()},
                    {"rhs_evaluations", p.rhs_evaluations()},
                    {"internal_steps", p.internal_steps()}};
  extra["controller"] = law_list;
  extra["transport"] = "inprocess";
  extra["swaps"] = swaps_json(roster.swaps());
  return conductor.finish(wall, std::move(extra), opt.on_finish);
}

}  // namespace scole
