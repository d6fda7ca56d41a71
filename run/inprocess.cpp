#include "run/inprocess.hpp"

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <thread>
#include <vector>

#include "common/lockstep/node.hpp"
#include "common/proof/proof.hpp"
#include "nodes/components.hpp"
#include "nodes/plant/plant_node.hpp"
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
  // The bus reaches no other process, but its grants and Status are proven all the same: one
  // node runtime, one way.
  base.key = proof::new_key();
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
                s.sc.dt_ns, s.sc.steps - 1, checked_window(opt.grant_window), o.key),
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

// The nodes of an in-process run, one of each kind of the table (nodes/components.hpp) and one
// per controller instance the run starts with, each with its context and runner. Every
// endpoint exists before any node starts, so every match holds at once.
class Nodes {
 public:
  Nodes(const RunSetup& s, const lockstep::ProcessOptions& base, const RunOptions& opt)
      : s_(s), setup_(&s, [](const RunSetup*) {}), base_(base), opt_(opt), roster_(s.sc) {
    for (const auto& kind : component_kinds()) {
      if (!kind.per_instance) add(kind, kind.name);
      for (const auto& inst :
           kind.per_instance ? startup_instances(s.sc) : std::vector<ControllerInstance>{})
        add(kind, inst.name);
    }
    for (const auto& n : nodes_) names_.insert(n.ctx->options.name);
  }

  // Started in data-flow order (the plant publishes the design model the controllers need);
  // stepped with the kinds that close the loop last: one pass over the nodes is one step of
  // the chain.
  void start(Conductor& conductor) {
    for (auto& n : nodes_) n.runner->start(std::chrono::nanoseconds(0));
    for (auto& n : nodes_)
      if (n.kind->per_instance) law_names_[n.ctx->options.name] = n.node->ready_text();
    for (auto& n : nodes_)
      if (!n.kind->closes_loop) order_.push_back(n.runner.get());
    for (auto& n : nodes_)
      if (n.kind->closes_loop) order_.push_back(n.runner.get());
    for (const auto& n : nodes_)
      conductor.member(n.ctx->options.name, n.ctx->participant.dds().id());
  }

  // One pass over the nodes; true if any made progress.
  bool pump() {
    bool progress = false;
    for (size_t i = 0; i < order_.size(); ++i)
      progress = order_[i]->pump(std::chrono::nanoseconds(0)) || progress;
    return progress;
  }
  bool finished() const {
    for (auto* r : order_)
      if (r->phase() != lockstep::Runner::Phase::Finished) return false;
    return true;
  }

  // A controller swapped out and later swapped in again gets a new node, as a distributed run
  // starts new processes for it: it joins at the step in flight and computes in shadow until
  // its swap.
  void restart_retired(Conductor& conductor) {
    for (size_t i = 0; i < nodes_.size(); ++i) {
      if (!nodes_[i].kind->per_instance || nodes_[i].retired ||
          nodes_[i].node->retire_reason().empty())
        continue;
      nodes_[i].retired = true;
      const std::string name = nodes_[i].ctx->options.name;
      const long long next = nodes_[i].node->fail_step() + 1;
      if (!roster_.active_from(find_instance(s_.sc, name).def, next)) continue;
      const ComponentKind& kind = *nodes_[i].kind;
      add(kind, name);
      Built& fresh = nodes_.back();
      fresh.runner->start(std::chrono::nanoseconds(0));
      conductor.member(name, fresh.ctx->participant.dds().id());
      order_.insert(order_.begin() + static_cast<long>(insert_at(kind)), fresh.runner.get());
    }
  }

  const std::vector<lockstep::Runner*>& order() const { return order_; }
  size_t members() const { return names_.size(); }
  const Roster& roster() const { return roster_; }
  // The law each controller instance said it runs when it started.
  const std::string& law_name(const std::string& instance) const { return law_names_.at(instance); }
  // The first node of a kind that closes the loop (the plant, for the summary), or null.
  const lockstep::Node* loop_closer() const {
    for (const auto& n : nodes_)
      if (n.kind->closes_loop) return n.node.get();
    return nullptr;
  }

 private:
  struct Built {
    const ComponentKind* kind;
    std::unique_ptr<lockstep::NodeContext> ctx;
    std::unique_ptr<lockstep::Node> node;
    std::unique_ptr<lockstep::Runner> runner;
    bool retired = false;
  };
  void add(const ComponentKind& kind, const std::string& name) {
    lockstep::ProcessOptions o = base_;
    o.component = kind.name;
    o.name = name;
    Built b{&kind, std::make_unique<lockstep::NodeContext>(o), nullptr, nullptr};
    b.node = kind.make({*b.ctx, setup_, kind.per_instance ? law_of(name) : nullptr});
    b.runner = std::make_unique<lockstep::Runner>(*b.node);
    nodes_.push_back(std::move(b));
  }
  // The law of an external controller given by the caller (null: the project's laws).
  LawFactory law_of(const std::string& instance) const {
    const ControllerDef& d =
        s_.sc.controllers.at(static_cast<size_t>(find_instance(s_.sc, instance).def));
    auto it = opt_.external_laws.find(d.name);
    return is_external(d) && it != opt_.external_laws.end() ? it->second : nullptr;
  }
  // Where a node of `kind` started anew goes in the stepping order: before the first node of
  // a later kind on the chain (the actuators), else before the loop's closers.
  size_t insert_at(const ComponentKind& kind) const {
    for (size_t i = 0; i < order_.size(); ++i) {
      const auto& k = component_kind(order_[i]->node().options().component);
      if (k.closes_loop || (place_of(k) > place_of(kind) && !k.ahead_of_chain)) return i;
    }
    return order_.size();
  }

  const RunSetup& s_;
  std::shared_ptr<const RunSetup> setup_;
  lockstep::ProcessOptions base_;
  const RunOptions& opt_;
  Roster roster_;
  std::deque<Built> nodes_;  // a deque: a node's context stays where it is as nodes are added
  std::vector<lockstep::Runner*> order_;
  std::set<std::string> names_;
  std::map<std::string, std::string> law_names_;
};

// The summary's account of the plant and the laws, beside the conductor's.
nlohmann::json inprocess_extra(const RunSetup& s, const Nodes& nodes) {
  const auto instances = startup_instances(s.sc);
  std::string law_list;
  for (int def : nodes.roster().ever_active())
    for (const auto& inst : instances)
      if (inst.def == def) {
        law_list += (law_list.empty() ? "" : "; ") + nodes.law_name(inst.name);
        if (inst.per_node) law_list += " per node";
        break;
      }
  const Plant& p = dynamic_cast<const PlantNode&>(*nodes.loop_closer()).component().plant();
  nlohmann::json extra;
  extra["plant"] = {{"order", s.sc.plant.order == PlantOrder::Full ? "full" : "quasi_modal"},
                    {"modes", p.n_modes()},
                    {"dof", p.dof()},
                    {"design_modes", s.sc.design_modes_or_plant()},
                    {"rhs_evaluations", p.rhs_evaluations()},
                    {"internal_steps", p.internal_steps()}};
  extra["controller"] = law_list;
  extra["transport"] = "inprocess";
  extra["swaps"] = swaps_json(nodes.roster().swaps());
  return extra;
}

}  // namespace

nlohmann::json run_inprocess(const RunSetup& s, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  lockstep::ProcessOptions base =
      inprocess_options(s.sc.source_path, s.sc.name + "-inprocess", s.sc.steps);
  base.grant_window = opt.grant_window;
  base.record_batch = lockstep::checked_record_batch(opt.record_batch, "--record-batch");
  Conductor conductor(s, base, opt);
  Nodes nodes(s, base, opt);
  nodes.start(conductor);
  conductor.begin();
  for (;;) {
    bool progress = nodes.pump();
    nodes.restart_retired(conductor);
    progress = conductor.pump(nodes.members()) || progress;
    if (nodes.finished()) break;
    if (!progress && !conductor.wait_for_slot())
      throw std::runtime_error(conductor.stall_report(nodes.order()));
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return conductor.finish(wall, inprocess_extra(s, nodes), opt.on_finish);
}

}  // namespace scole
