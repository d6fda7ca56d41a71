#include "nodes/sensors/sensors_node.hpp"

#include "common/lockstep/eigen_copy.hpp"
#include "nodes/plant/plant_samples.hpp"
#include "nodes/topics.hpp"
#include "scenario/roster.hpp"

namespace scole {

SensorComponent::SensorComponent(const RunSetup& s) : s_(s), bank_(s.sensors, s.sc.seed) {}

Eigen::VectorXd SensorComponent::measure(long long k, const PlantOutput& o) const {
  return bank_.measure(k, sensor_truth(s_, o));
}

Eigen::VectorXd SensorComponent::measure(long long k, const dds::PlantStateSample& x) const {
  return bank_.measure(k, sensor_truth(s_, x.x.data(), x.x_dot.data(), x.x_ddot.data()));
}

SensorsNode::SensorsNode(lockstep::NodeContext& c, std::shared_ptr<const RunSetup> setup)
    : Node(c),
      s_(setup ? setup
               : load_setup(c.options.scenario_path, c.options.steps, SetupParts::Placement)),
      sensors_(*s_) {
  set_run_steps(s_->sc.steps);
  using namespace lockstep;
  const Scenario& sc = s_->sc;
  // One measurement of every channel a step, read by every controller instance: a per-node
  // one picks its collocated channels from it.
  if (!sc.controllers.empty()) {
    out_ = output<dds::MeasurementSample>(kTopicMeasurement, startup_instances(sc).size(), true);
    record(out_, kTopicRecordMeasurement);  // the recorder, in batches
  }
  const int dof = s_->fe.dof();
  states_ = input<dds::PlantStateSample>(
      kTopicPlantState, 1, false,
      [dof](const dds::PlantStateSample& x) { return check_plant_state(x, dof); }, sc.steps);
  m_.run_id = run_id();
}

lockstep::Step SensorsNode::compute(long long k) {
  const Eigen::VectorXd y = sensors_.measure(k, states_->pop(k));
  if (out_) {
    m_.step = k;
    m_.values = lockstep::vec(y);
    out_->write(m_);
  }
  return lockstep::Step::Next;
}

}  // namespace scole
