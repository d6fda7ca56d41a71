// The actuators node: Eq. (27) for every actuator over one step, from the maneuver command and
// the feedback of every active controller instance.
//
//   in   scole/command           Command(k) per controller instance   controllers (durable)
//   in   scole/maneuver_command  ManeuverCommand(k)                   maneuver    1 writer
//   out  scole/actuator_force    ActuatorForce(k)                     plant, recorder
//
// Step k waits for the command of every instance the roster makes active at k (the scenario
// plus the swap list of the grants) and for the maneuver command; each instance's command is
// scattered to its actuators in a fixed order (no sums).
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/sample_wait.hpp"
#include "common/lockstep/node.hpp"
#include "scenario/roster.hpp"
#include "scenario/setup.hpp"

namespace scole {

class ActuatorComponent {
 public:
  explicit ActuatorComponent(const RunSetup& s);
  // Applies the command delay to `feedback`, adds it to `maneuver` (maneuver_command(s, k),
  // from the maneuver node), runs Eq. (27).
  ActuatorStep step(long long k, const Eigen::VectorXd& maneuver, const Eigen::VectorXd& feedback);

 private:
  const RunSetup& s_;
  ActuatorBank bank_;
  std::deque<Eigen::VectorXd> delay_;
};

// The feedback commands of the controller instances, kept by instance and step until used.
// A command is rejected (counted) when it is from another run or an unknown instance, for a
// step already used or beyond the run, a duplicate, or of the wrong length or non-finite.
class CommandInbox : public lockstep::InputPort {
 public:
  // Takes a command only from the controller its `controller` key names (SourceGate).
  CommandInbox(std::unique_ptr<dds::Reader<dds::CommandSample>> r, const Scenario& sc,
               std::string run_id, const lockstep::Participant* ls = nullptr);
  bool poll(std::chrono::nanoseconds timeout) override;
  bool has(long long) const override { return false; }  // asked by instance: has(name, k)
  long long rejected() const override { return rejected_ + gate_.rejected(); }
  std::map<dds::Source, long long> rejected_by() const override { return gate_.rejected_by(); }
  std::optional<std::vector<dds::Source>> writer_sources() override {
    return r_->matched_sources();
  }
  bool wait_for_writers(std::size_t n, std::chrono::nanoseconds t) override {
    return r_->wait_for_writers(n, t);
  }
  bool has(const std::string& instance, long long k) const;
  const dds::CommandSample& get(const std::string& instance, long long k) const;
  // Step k is used: it and everything before it is stale now.
  void consume(long long k);
  // How many commands the step waits for: the next poll wakes once that many came (when the
  // reader can count them, dds::SampleWait), not for each.
  void expect(std::size_t n) { expect_ = n; }

 private:
  std::unique_ptr<dds::Reader<dds::CommandSample>> r_;
  dds::SampleWait* counted_;  // r_ as a SampleWait, or null
  std::size_t expect_ = 1;
  bool counting_ = false;  // counted_ is used
  std::string run_id_;
  long long last_;
  std::map<std::string, size_t> sizes_;
  std::map<std::string, lockstep::StepMap<dds::CommandSample>> pending_;
  lockstep::SourceGate<dds::CommandSample> gate_;
  long long next_ = 0;
  long long rejected_ = 0;
};

class ActuatorsNode : public lockstep::Node {
 public:
  ActuatorsNode(lockstep::NodeContext& c, std::shared_ptr<const RunSetup> setup = nullptr);
  void on_grant() override;
  bool ready_for(long long k) override;
  lockstep::InputPort* blocking_input(long long k) override;
  std::string waiting_detail(long long k) const override;
  lockstep::Step compute(long long k) override;

 private:
  // The first instance active at k whose command is not in, or null; how many are not.
  const ControllerInstance* missing(long long k) const;
  std::size_t missing_count(long long k) const;
  std::shared_ptr<const RunSetup> s_;
  Roster roster_;
  std::vector<ControllerInstance> instances_;
  ActuatorComponent actuators_;
  lockstep::Output<dds::ActuatorForceSample>* force_;
  CommandInbox* cmds_;
  lockstep::Inbox<dds::ManeuverCommandSample>* mans_;
  int version_ = 0;  // Participant::swaps_version() before any grant
  Eigen::VectorXd fb_;
  dds::ActuatorForceSample out_;  // kept from step to step
};

}  // namespace scole
