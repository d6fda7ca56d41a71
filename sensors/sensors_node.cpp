#include "sensors_node.hpp"

#include <algorithm>
#include <map>

#include "lockstep/eigen_copy.hpp"
#include "plant/plant_samples.hpp"
#include "roster.hpp"

namespace scole {

SensorComponent::SensorComponent(const RunSetup& s) : s_(s), bank_(s.sensors, s.sc.seed) {}

Eigen::VectorXd SensorComponent::measure(long long k, const PlantOutput& o) const {
  return bank_.measure(k, sensor_truth(s_, o));
}

Eigen::VectorXd SensorComponent::measure(long long k, const dds::PlantStateSample& x) const {
  return bank_.measure(k, sensor_truth(s_, x.x.data(), x.x_dot.data(), x.x_ddot.data()));
}

SensorsNode::SensorsNode(lockstep::NodeContext& c, std::shared_ptr<const RunSetup> setup)
    : Node(c), s_(setup ? setup : load_setup(c.options.scenario_path, c.options.steps)),
      sensors_(*s_) {
  set_run_steps(s_->sc.steps);
  using namespace lockstep;
  const Scenario& sc = s_->sc;
  // Who reads what: the full measurement for every centralized controller, one topic per
  // actuator for the per-node ones.
  bool full = false;
  std::vector<int> node_acts;
  for (const auto& d : sc.controllers) {
    if (!d.per_node) full = true;
    else
      for (int a : d.actuators)
        if (std::find(node_acts.begin(), node_acts.end(), a) == node_acts.end()) node_acts.push_back(a);
  }
  std::sort(node_acts.begin(), node_acts.end());
  size_t full_readers = 0;
  std::map<int, size_t> node_readers;
  for (const auto& inst : startup_instances(sc)) {
    if (inst.per_node) ++node_readers[inst.actuators[0]];
    else ++full_readers;
  }
  if (full) full_ = output<dds::MeasurementSample>(kTopicMeasurement, full_readers, true);
  for (int a : node_acts)
    nodes_.push_back({node_channels(s_->design, a),
                      output<dds::MeasurementSample>(
                          node_measurement_topic(sc.actuators[static_cast<size_t>(a)].name),
                          node_readers[a], true)});
  const int dof = s_->fe.dof();
  states_ = input<dds::PlantStateSample>(
      kTopicPlantState, 1, false,
      [dof](const dds::PlantStateSample& x) { return check_plant_state(x, dof); }, sc.steps);
  m_.run_id = mn_.run_id = run_id();
}

lockstep::Step SensorsNode::compute(long long k) {
  const Eigen::VectorXd y = sensors_.measure(k, states_->pop(k));
  m_.step = mn_.step = k;
  if (full_) {
    m_.values = lockstep::vec(y);
    full_->write(m_);
  }
  for (const auto& n : nodes_) {
    mn_.values.resize(n.channels.size());
    for (size_t i = 0; i < n.channels.size(); ++i) mn_.values[i] = y(n.channels[i]);
    n.out->write(mn_);
  }
  return lockstep::Step::Next;
}

}  // namespace scole
