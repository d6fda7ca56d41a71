// The plant node: the SCOLE structure under the maneuver and the actuator forces.
//
//   in   scole/actuator_force  ActuatorForce(k)   actuators   1 writer   the force over [t_k,
//   t_k+1] out  scole/plant_state     PlantState(k)      sensors, recorder      x, x_dot, x_ddot
//   (ft, rad), modal u out  scole/design_model    DesignModelSample  controllers (durable)  what a
//   controller designs from
//
// Step -1 (needs grant 0) publishes PlantState(0); step k >= 0 takes ActuatorForce(k) and
// publishes PlantState(k + 1). A small-motion or integrator failure fails the node at the
// step whose state broke.
#pragma once

#include <memory>

#include "common/lockstep/node.hpp"
#include "scenario/setup.hpp"

namespace scole {

std::unique_ptr<Plant> make_plant(const RunSetup& s);

// The plant's logic: advances one step under an actuator step.
class PlantComponent {
 public:
  explicit PlantComponent(const RunSetup& s);
  const PlantOutput& output() const { return out_; }  // at the current step
  long long step() const { return k_; }
  // Advances from step k (the current one) to k + 1. Returns "" or the failure's cause (the
  // integrator failed, or the state broke the small-motion limits); on failure the output is
  // left at step k.
  std::string advance(const ActuatorStep& a);
  const Plant& plant() const { return *plant_; }

 private:
  const RunSetup& s_;
  std::unique_ptr<Plant> plant_;
  PlantOutput out_, next_;  // next_: the state being checked (storage kept from step to step)
  long long k_ = 0;
};

class PlantNode : public lockstep::Node {
 public:
  // `setup` shared with other nodes of an in-process run, or null: built from the scenario.
  PlantNode(lockstep::NodeContext& c, std::shared_ptr<const RunSetup> setup = nullptr);
  void prepare() override;
  long long first_step() const override { return -1; }
  long long grant_needed(long long k) const override { return k < 0 ? 0 : k; }
  bool ready_for(long long k) override;
  lockstep::InputPort* blocking_input(long long k) override;
  lockstep::Step compute(long long k) override;
  const PlantComponent& component() const { return plant_; }

 private:
  std::shared_ptr<const RunSetup> s_;
  PlantComponent plant_;
  lockstep::Output<dds::PlantStateSample>* state_;
  lockstep::Output<dds::DesignModelSampleData>* design_;
  lockstep::Inbox<dds::ActuatorForceSample>* forces_;
  ActuatorStep in_;  // kept from step to step: no allocation once sized
  dds::PlantStateSample out_;
};

}  // namespace scole
