#include "nodes/controller/controller_node.hpp"

#include <chrono>
#include <cmath>
#include <iostream>

#include "common/lockstep/eigen_copy.hpp"
#include "nodes/plant/plant_samples.hpp"
#include "nodes/topics.hpp"

namespace scole {

ControllerNode::ControllerNode(lockstep::NodeContext& c, LawFactory make_law)
    : ControllerNode(c, load_for_run(c.options.scenario_path, c.options.steps),
                     std::move(make_law)) {}

ControllerNode::ControllerNode(lockstep::NodeContext& c, const Scenario& sc, LawFactory make_law)
    : Node(c),
      sc_(sc),
      make_law_(std::move(make_law)),
      inst_(find_instance(sc_, options().name)),
      roster_(sc_) {
  using namespace lockstep;
  set_run_steps(sc_.steps);
  cmd_ = output<dds::CommandSample>(kTopicCommand, 1, true);     // actuators
  shadow_ = output<dds::CommandSample>(kTopicShadowCommand, 1);  // recorder
  meas_ = input<dds::MeasurementSample>(
      kTopicMeasurement, 1, true,
      [this](const dds::MeasurementSample& m) { return check_measurement(m.values); });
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
      const DesignModel design = from_sample(d);
      law_ = make_instance_law(design, sc_, inst_, make_law_);
      channels_ = design.sensors.size();
      every_channel_ = law_.sensors.size() == channels_;
      for (size_t i = 0; every_channel_ && i < channels_; ++i)
        every_channel_ = law_.sensors[i] == static_cast<int>(i);
      y_.resize(static_cast<Eigen::Index>(law_.sensors.size()));
      // Read once: the reader goes, and with it whatever an outsider writes on the topic
      // later (a reader never taken from would keep it, up to dds::kReaderSamples).
      design_->close();
      return;
    }
    if (std::chrono::steady_clock::now() - t0 > lockstep::kMatchTimeout)
      throw std::runtime_error("no design model from the plant in " +
                               std::to_string(lockstep::kMatchTimeout.count()) + " s");
  }
}

std::string ControllerNode::check_measurement(const std::vector<double>& v) const {
  if (v.size() != channels_)
    return "measurement: " + std::to_string(v.size()) + " values, expected " +
           std::to_string(channels_);
  for (int c : law_.sensors)
    if (!std::isfinite(v[static_cast<size_t>(c)]))
      return "measurement: non-finite value of channel " + std::to_string(c);
  return "";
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
  // The instance's channels of the full measurement, in the order its law reads them.
  if (every_channel_) {
    y_ = lockstep::vec(m.values);
  } else {
    for (size_t i = 0; i < law_.sensors.size(); ++i)
      y_(static_cast<Eigen::Index>(i)) = m.values[static_cast<size_t>(law_.sensors[i])];
  }
  const Eigen::VectorXd fb = law_.law->command(k, y_);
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
  return lockstep::node_main(
      "controller", argc, argv, topic_writers(), [&](lockstep::NodeContext& c) {
        return std::unique_ptr<lockstep::Node>(std::make_unique<ControllerNode>(c, make_law));
      });
}

}  // namespace scole
