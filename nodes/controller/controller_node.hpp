// The controller node: one controller instance (a whole controller, or one node of a per-node
// one) computing the feedback command of every step it gets a measurement for, from the design
// model alone (no FE code: the model comes from the plant over DDS).
//
//   in   scole/design_model               DesignModelSample  plant (durable), before Ready
//   in   scole/measurement                Measurement(k)     sensors (durable): every channel;
//                                                                a per-node instance reads its own
//   out  scole/command                    Command(k)         actuators (durable): when active
//   out  scole/shadow_command             Command(k)         recorder: when not (yet) active
//
// The roster (scenario + the grants' swap list) says whether a command drives the actuators,
// is a shadow, or whether the instance has retired (it then ends). It starts at the first
// measurement it gets (a late joiner: the step in flight); a shadow that fell behind skips
// ahead, an active one never does.
#pragma once

#include <deque>
#include <memory>
#include <vector>

#include "common/lockstep/node.hpp"
#include "scenario/roster.hpp"

namespace scole {

class ControllerNode : public lockstep::Node {
 public:
  // `make_law`: a law of one's own (null: the project's laws, make_controller).
  explicit ControllerNode(lockstep::NodeContext& c, LawFactory make_law = nullptr);
  // In process: the scenario given directly (the design model still comes from the plant).
  ControllerNode(lockstep::NodeContext& c, const Scenario& sc, LawFactory make_law = nullptr);
  void prepare() override;
  std::string ready_text() const override { return law_.law ? law_.law->name() : ""; }
  long long adjust_step(long long k) override;
  void on_grant() override;
  lockstep::Step compute(long long k) override;
  const ControllerInstance& instance() const { return inst_; }

 private:
  // Commands computed and not yet known to be final: a fallback swap can make this instance
  // active at a step it computed in shadow; those are then sent to the actuators.
  struct Computed {
    long long step;
    std::vector<double> values;
    bool sent_active;
  };
  // Why a measurement cannot be used (its length, a non-finite channel the law reads), or "".
  std::string check_measurement(const std::vector<double>& v) const;
  Scenario sc_;
  LawFactory make_law_;
  ControllerInstance inst_;
  Roster roster_;
  InstanceLaw law_;
  // The full measurement's length (the design's channels), whether the law reads every one,
  // and the channels it reads, gathered.
  size_t channels_ = 0;
  bool every_channel_ = false;
  Eigen::VectorXd y_;
  lockstep::Output<dds::CommandSample>* cmd_;
  lockstep::Output<dds::CommandSample>* shadow_;
  dds::Reader<dds::DesignModelSampleData>* design_;
  lockstep::Inbox<dds::MeasurementSample>* meas_;
  std::deque<Computed> history_;
  bool started_ = false;
  long long last_done_ = -1;
  int version_ = 0;  // Participant::swaps_version() before any grant
  dds::CommandSample c_;
};

// The main of a controller process with a law of one's own: a controller built outside the
// project (find_package(scole)) is this one line. Exit codes as lockstep::node_main.
int controller_main(int argc, char** argv, LawFactory make_law);

}  // namespace scole
