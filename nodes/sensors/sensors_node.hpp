// The sensors node: the sensor emulation (bias, seeded noise, quantization) of every channel.
//
//   in   scole/plant_state              PlantState(k)    plant        1 writer
//   out  scole/measurement   Measurement(k)   every controller instance (durable): every channel;
//                                             a per-node instance picks its collocated ones
//
// Durable: a controller that joins late (swapped in, restarted) gets the step in flight.
#pragma once

#include <memory>

#include "common/lockstep/node.hpp"
#include "scenario/setup.hpp"

namespace scole {

class SensorComponent {
 public:
  explicit SensorComponent(const RunSetup& s);
  Eigen::VectorXd measure(long long k, const PlantOutput& o) const;
  // From a PlantState as it came (checked already: every DOF there).
  Eigen::VectorXd measure(long long k, const dds::PlantStateSample& x) const;

 private:
  const RunSetup& s_;
  SensorBank bank_;
};

class SensorsNode : public lockstep::Node {
 public:
  SensorsNode(lockstep::NodeContext& c, std::shared_ptr<const RunSetup> setup = nullptr);
  lockstep::Step compute(long long k) override;

 private:
  std::shared_ptr<const RunSetup> s_;
  SensorComponent sensors_;
  lockstep::Inbox<dds::PlantStateSample>* states_;
  lockstep::Output<dds::MeasurementSample>* out_ = nullptr;  // null: no controller at all
  dds::MeasurementSample m_;
};

}  // namespace scole
