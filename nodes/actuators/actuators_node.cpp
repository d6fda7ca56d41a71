#include "nodes/actuators/actuators_node.hpp"

#include "common/lockstep/eigen_copy.hpp"
#include "nodes/actuators/actuator_samples.hpp"
#include "nodes/topics.hpp"

namespace scole {

ActuatorComponent::ActuatorComponent(const RunSetup& s) : s_(s), bank_(s.actuators) {}

ActuatorStep ActuatorComponent::step(long long k, const Eigen::VectorXd& maneuver,
                                     const Eigen::VectorXd& feedback) {
  const int p = static_cast<int>(s_.actuators.size());
  if (feedback.size() != p || !feedback.allFinite())
    throw std::invalid_argument("feedback command of step " + std::to_string(k) + ": expected " +
                                std::to_string(p) + " finite values");
  if (maneuver.size() != p || !maneuver.allFinite())
    throw std::invalid_argument("maneuver command of step " + std::to_string(k) + ": expected " +
                                std::to_string(p) + " finite values");
  ActuatorStep a;
  a.step = k;
  // Sec. VI.a: a command computed at t_k acts from t_{k+delay}.
  delay_.push_back(feedback);
  if (static_cast<int>(delay_.size()) > s_.sc.command_delay_steps) {
    a.feedback = delay_.front();
    delay_.pop_front();
  } else {
    a.feedback = Eigen::VectorXd::Zero(p);
  }
  a.command = maneuver + a.feedback;
  a.profile = with_disturbance(s_, k, bank_.step(k, actuator_input(s_, a.command), s_.sc.dt_s()));
  a.force_end = bank_.force();
  return a;
}

CommandInbox::CommandInbox(std::unique_ptr<dds::Reader<dds::CommandSample>> r, const Scenario& sc,
                           std::string run_id, const lockstep::Participant* ls)
    : r_(std::move(r)),
      counted_(dynamic_cast<dds::SampleWait*>(r_.get())),
      run_id_(std::move(run_id)),
      last_(sc.steps - 1),
      gate_(ls) {
  for (auto& c : all_instances(sc)) sizes_[c.name] = c.actuators.size();
}

bool CommandInbox::poll(std::chrono::nanoseconds timeout) {
  // Counted once a step first waits for more than one command (a single controller instance
  // needs no count: the reader's own wait wakes for it); from then on every take is.
  if (counted_ && (counting_ || expect_ > 1)) {
    counting_ = true;
    counted_->wait_for_samples(expect_, timeout);
    timeout = std::chrono::nanoseconds(0);  // what came is taken now, all of it
  }
  return gate_.poll(
      *r_, timeout, [](const dds::CommandSample& c) -> const std::string& { return c.controller; },
      [&](dds::CommandSample& c) {
        auto it = sizes_.find(c.controller);
        if (c.run_id != run_id_ || it == sizes_.end() || c.step < next_ || c.step > last_ ||
            (pending_.count(c.controller) && pending_[c.controller].has(c.step)) ||
            !lockstep::check_values(c.values, it->second, "command").empty()) {
          ++rejected_;
        } else {
          pending_[c.controller].put(c.step, c);
        }
      });
}

bool CommandInbox::has(const std::string& instance, long long k) const {
  auto it = pending_.find(instance);
  return it != pending_.end() && it->second.has(k);
}

const dds::CommandSample& CommandInbox::get(const std::string& instance, long long k) const {
  return pending_.at(instance).at(k);
}

void CommandInbox::consume(long long k) {
  for (auto& [name, q] : pending_) q.drop_before(k + 1);
  next_ = k + 1;
}

ActuatorsNode::ActuatorsNode(lockstep::NodeContext& c, std::shared_ptr<const RunSetup> setup)
    : Node(c),
      s_(setup ? setup
               : load_setup(c.options.scenario_path, c.options.steps, SetupParts::Placement)),
      roster_(s_->sc),
      instances_(all_instances(s_->sc)),
      actuators_(*s_) {
  set_run_steps(s_->sc.steps);
  using namespace lockstep;
  const Scenario& sc = s_->sc;
  const size_t p = s_->actuators.size();
  force_ = output<dds::ActuatorForceSample>(kTopicActuatorForce, 1);  // plant
  record(force_, kTopicRecordActuatorForce);                          // the recorder, in batches
  cmds_ = input_port(std::make_unique<CommandInbox>(
                         participant().dds().make_reader<dds::CommandSample>(kTopicCommand, {true}),
                         sc, run_id(), &participant()),
                     kTopicCommand, startup_instances(sc).size(), false);
  mans_ = input<dds::ManeuverCommandSample>(kTopicManeuverCommand, 1, false,
                                            [p](const dds::ManeuverCommandSample& m) {
                                              return check_values(m.values, p, "maneuver command");
                                            });
  fb_.resize(static_cast<Eigen::Index>(p));
}

void ActuatorsNode::on_grant() { follow_swaps(participant(), roster_, version_); }

const ControllerInstance* ActuatorsNode::missing(long long k) const {
  for (const auto& c : instances_)
    if (roster_.active(c.def, k) && !cmds_->has(c.name, k)) return &c;
  return nullptr;
}

std::size_t ActuatorsNode::missing_count(long long k) const {
  std::size_t n = 0;
  for (const auto& c : instances_)
    if (roster_.active(c.def, k) && !cmds_->has(c.name, k)) ++n;
  return n;
}

bool ActuatorsNode::ready_for(long long k) { return !missing(k) && mans_->has(k); }

lockstep::InputPort* ActuatorsNode::blocking_input(long long k) {
  if (const std::size_t n = missing_count(k)) {
    cmds_->expect(n);
    return cmds_;
  }
  return mans_->has(k) ? nullptr : mans_;
}

std::string ActuatorsNode::waiting_detail(long long k) const {
  const ControllerInstance* m = missing(k);
  return m ? " (command of " + m->name + ")" : std::string(" (maneuver command)");
}

lockstep::Step ActuatorsNode::compute(long long k) {
  // Scatter each active instance's command to its actuators (a fixed order; no sums).
  fb_.setZero();
  for (const auto& c : instances_)
    if (roster_.active(c.def, k)) scatter(c, cmds_->get(c.name, k).values.data(), fb_);
  cmds_->consume(k);
  const Eigen::VectorXd man = lockstep::vec(mans_->pop(k).values);
  to_sample(run_id(), actuators_.step(k, man, fb_), out_);
  force_->write(out_);
  return lockstep::Step::Next;
}

}  // namespace scole
