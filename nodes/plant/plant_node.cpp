#include "nodes/plant/plant_node.hpp"

#include "nodes/actuators/actuator_samples.hpp"
#include "nodes/plant/plant_samples.hpp"
#include "nodes/topics.hpp"

namespace scole {

std::unique_ptr<Plant> make_plant(const RunSetup& s) {
  if (s.parts != SetupParts::Full)
    throw std::logic_error("the plant needs a full setup (make_setup with SetupParts::Full)");
  ReferenceMotion ref = ReferenceMotion::rest();
  if (s.sc.maneuver.enabled) {
    const Maneuver m = s.reference;
    ref.theta_dot = [m](double t) { return m.theta_dot(t); };
    ref.theta_ddot = [m](double t) { return m.theta_ddot(t); };
    ref.breakpoints_s = {m.switch_time(), m.duration()};
    ref.theta = [m](double t) { return m.theta(t); };
  }
  auto p = std::make_unique<Plant>(s.fe, s.ma, s.rt, s.sc.plant, s.B, s.Va, s.Vc, ref);
  p->set_state(Eigen::VectorXd::Zero(s.fe.dof()), Eigen::VectorXd::Zero(s.fe.dof()));
  return p;
}

PlantComponent::PlantComponent(const RunSetup& s) : s_(s), plant_(make_plant(s)) {
  out_ = plant_->output();
}

std::string PlantComponent::advance(const ActuatorStep& a) {
  if (a.step != k_)
    throw std::logic_error("plant at step " + std::to_string(k_) + " given actuator step " +
                           std::to_string(a.step));
  try {
    plant_->advance(a.profile);
  } catch (const std::exception& e) {
    return e.what();
  }
  plant_->output(next_);
  const std::string bad = check_state(s_, next_);
  if (!bad.empty()) return bad;
  std::swap(out_, next_);
  ++k_;
  return "";
}

PlantNode::PlantNode(lockstep::NodeContext& c, std::shared_ptr<const RunSetup> setup)
    : Node(c),
      s_(setup ? setup : load_setup(c.options.scenario_path, c.options.steps)),
      plant_(*s_) {
  set_run_steps(s_->sc.steps);
  using namespace lockstep;
  const int p = static_cast<int>(s_->actuators.size());
  //                                       topic                 peers durable
  state_ = output<dds::PlantStateSample>(kTopicPlantState, 1);          // sensors
  record(state_, kTopicRecordPlantState);                               // the recorder, in batches
  design_ = output<dds::DesignModelSampleData>(kTopicDesign, 1, true);  // controller(s)
  forces_ = input<dds::ActuatorForceSample>(
      kTopicActuatorForce, 1, false,
      [p](const dds::ActuatorForceSample& f) { return check_actuator_force(f, p); });
}

void PlantNode::prepare() {
  design_->write(to_sample(run_id(), s_->design));  // durable: a late controller gets it too
}

bool PlantNode::ready_for(long long k) { return k < 0 || forces_->has(k); }

lockstep::InputPort* PlantNode::blocking_input(long long k) { return k < 0 ? nullptr : forces_; }

lockstep::Step PlantNode::compute(long long k) {
  if (k < 0) {
    const std::string bad = check_state(*s_, plant_.output());
    if (!bad.empty()) return fail(0, bad);
    to_sample(run_id(), 0, plant_.output(), out_);
    state_->write(out_);
    return lockstep::Step::Next;
  }
  from_sample(forces_->pop(k), in_);
  const std::string bad = plant_.advance(in_);
  if (!bad.empty()) return fail(k + 1, bad);
  to_sample(run_id(), k + 1, plant_.output(), out_);
  state_->write(out_);
  return lockstep::Step::Next;
}

}  // namespace scole
