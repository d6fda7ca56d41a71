#include "controller_node.hpp"

#include <chrono>
#include <iostream>

#include "lockstep/eigen_copy.hpp"
#include "plant/plant_samples.hpp"

namespace scole {

namespace {
std::string input_topic(const Scenario& sc, const ControllerInstance& inst) {
  return inst.per_node
             ? lockstep::node_measurement_topic(sc.actuators[static_cast<size_t>(inst.actuators[0])].name)
             : std::string(lockstep::kTopicMeasurement);
}
}  // namespace

ControllerNode::ControllerNode(lockstep::NodeContext& c, LawFactory make_law)
    : ControllerNode(c, load_for_run(c.options.scenario_path, c.options.steps),
                     std::move(make_law)) {}

ControllerNode::ControllerNode(lockstep::NodeContext& c, const Scenario& sc, LawFactory make_law)
    : Node(c), sc_(sc), make_law_(std::move(make_law)), inst_(find_instance(sc_, options().name)),
      roster_(sc_) {
  using namespace lockstep;
  set_run_steps(sc_.steps);
  cmd_ = output<dds::CommandSample>(kTopicCommand, 1, true);  // actuators
  shadow_ = output<dds::CommandSample>(kTopicShadowCommand, 1);  // recorder
  const std::string in = input_topic(sc_, inst_);
  meas_ = input<dds::MeasurementSample>(in, 1, true, [this](const dds::MeasurementSample& m) {
    return check_values(m.values, ns_, "measurement");
  });
  design_ = reader<dds::DesignModelSampleData>(kTopicDesign, 1, true);
  c_.run_id = run_id();
  c_.controller = options().name;
}

void ControllerNode::prepare() {
  std::vector<dds::DesignModelSampleData> got;
  std::vector<dds::Source> from;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    got.clear();
    from.clear();
    design_->take_from(got, &from, std::chrono::milliseconds(100));
    // Only the plant's: the ports matched once the grants' roster named it (node runtime).
    for (std::size_t i = 0; i < got.size(); ++i) {
      const auto& d = got[i];
      if (d.run_id != run_id()) continue;
      if (participant().vet("plant", from[i]) != lockstep::Vetted::Member) {
        std::cerr << "scole-controller: refused a design model written by participant "
                  << from[i].hex() << " (not the plant's)\n";
        continue;
      }
      law_ = make_instance_law(from_sample(d), sc_, inst_, make_law_);
      ns_ = law_.sensors.size();
      return;
    }
    if (std::chrono::steady_clock::now() - t0 > lockstep::kMatchTimeout)
      throw std::runtime_error("no design model from the plant in " +
                               std::to_string(lockstep::kMatchTimeout.count()) + " s");
  }
}

long long ControllerNode::adjust_step(long long k) {
  if (!started_) {
    if (meas_->first() < 0) return k;
    started_ = true;
    return meas_->first();
  }
  if (!meas_->has(k) && meas_->first() > k && !roster_.active(inst_.def, k))
    return meas_->first();  // a shadow that fell behind skips ahead; an active one never does
  return k;
}

void ControllerNode::on_grant() {
  if (!lockstep::follow_swaps(participant(), roster_, version_)) return;
  dds::CommandSample c{run_id(), options().name, 0, {}};
  for (auto& h : history_)
    if (!h.sent_active && roster_.active(inst_.def, h.step)) {
      c.step = h.step;
      c.values = h.values;
      cmd_->write(c);
      h.sent_active = true;
    }
}

lockstep::Step ControllerNode::compute(long long k) {
  if (k > 0 && roster_.active(inst_.def, k - 1) && !roster_.active(inst_.def, k) &&
      last_done_ == k - 1)
    return retire(k - 1, "retired at step " + std::to_string(k));  // the new one drives from k
  const dds::MeasurementSample& m = meas_->pop(k);
  const Eigen::VectorXd fb = law_.law->command(k, lockstep::vec(m.values));
  if (static_cast<size_t>(fb.size()) != inst_.actuators.size())
    throw std::logic_error("controller gave " + std::to_string(fb.size()) + " commands");
  c_.step = k;
  c_.values = lockstep::vec(fb);
  const bool on = roster_.active(inst_.def, k);
  (on ? cmd_ : shadow_)->write(c_);
  history_.push_back({k, c_.values, on});
  if (history_.size() > 512) history_.pop_front();
  last_done_ = k;
  return lockstep::Step::Next;
}

int controller_main(int argc, char** argv, LawFactory make_law) {
  return lockstep::node_main("controller", argc, argv, [&](lockstep::NodeContext& c) {
    return std::unique_ptr<lockstep::Node>(std::make_unique<ControllerNode>(c, make_law));
  });
}

}  // namespace scole
