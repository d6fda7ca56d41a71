#include "measurements.hpp"

#include <algorithm>
#include <limits>

#include "lockstep/lockstep.hpp"
#include "identities.hpp"
#include "roster.hpp"

namespace scole {

MeasurementTap::MeasurementTap(dds::Participant& part, const RunSetup& s, std::string run_id)
    : run_id_(std::move(run_id)),
      channels_(static_cast<int>(s.sensors.size())),
      last_(s.sc.steps - 1) {
  // The same choice of topics as the sensors node makes.
  bool full = false;
  std::vector<int> node_acts;
  for (const auto& d : s.sc.controllers) {
    if (!d.per_node)
      full = true;
    else
      for (int a : d.actuators)
        if (std::find(node_acts.begin(), node_acts.end(), a) == node_acts.end())
          node_acts.push_back(a);
  }
  std::sort(node_acts.begin(), node_acts.end());
  if (full) {
    Topic t{part.make_reader<dds::MeasurementSample>(lockstep::kTopicMeasurement, {true}), {}, -1};
    for (int i = 0; i < channels_; ++i) t.channels.push_back(i);
    topics_.push_back(std::move(t));
  }
  for (int a : node_acts)
    topics_.push_back(
        {part.make_reader<dds::MeasurementSample>(
             lockstep::node_measurement_topic(s.sc.actuators[static_cast<size_t>(a)].name), {true}),
         node_channels(s.design, a), -1});
}

bool MeasurementTap::wait_for_writers(std::chrono::nanoseconds timeout) {
  for (auto& t : topics_)
    if (!(ids_ ? wait_for_member_writers(*t.reader, *ids_, "sensors", 1, timeout)
               : t.reader->wait_for_writers(1, timeout)))
      return false;
  return true;
}

bool MeasurementTap::drain(RecordComponent& recorder) {
  bool any = false;
  for (auto& t : topics_) {
    buf_.clear();
    from_.clear();
    if (t.reader->take_from(buf_, &from_, std::chrono::nanoseconds(0)) == 0) continue;
    any = true;
    for (std::size_t j = 0; j < buf_.size(); ++j) {
      auto& m = buf_[j];
      if ((ids_ == nullptr || ids_->vet("sensors", from_[j])) && m.run_id == run_id_ && m.step >= next_ && m.step <= last_ && m.step > t.last_step &&
          m.values.size() == t.channels.size()) {
        t.last_step = m.step;
        auto it = pending_.find(m.step);
        if (it == pending_.end())
          it = pending_
                   .emplace(m.step,
                            std::make_pair(Eigen::VectorXd::Constant(
                                               channels_, std::numeric_limits<double>::quiet_NaN()),
                                           size_t{0}))
                   .first;
        for (size_t i = 0; i < t.channels.size(); ++i)
          it->second.first(t.channels[i]) = m.values[i];
        ++it->second.second;
      }
      t.reader->give_back(std::move(m));
    }
  }
  // A step is complete when every topic gave it (a durable topic repeats the step in flight
  // to a late reader; duplicates of a step already recorded are dropped above).
  while (!pending_.empty() && pending_.begin()->first == next_ &&
         pending_.begin()->second.second >= topics_.size()) {
    recorder.add_measurement(next_, pending_.begin()->second.first);
    pending_.erase(pending_.begin());
    ++next_;
  }
  return any;
}

}  // namespace scole
