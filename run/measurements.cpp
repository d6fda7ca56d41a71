#include "run/measurements.hpp"

#include <limits>

#include "common/lockstep/lockstep.hpp"
#include "common/lockstep/record_batch.hpp"
#include "nodes/topics.hpp"
#include "run/identities.hpp"
#include "scenario/roster.hpp"

namespace scole {

MeasurementTap::MeasurementTap(dds::Participant& part, const RunSetup& s, std::string run_id)
    : run_id_(std::move(run_id)),
      channels_(static_cast<int>(s.sensors.size())),
      last_(s.sc.steps - 1) {
  // The channels some controller reads: every one when a centralized controller exists, else
  // the collocated ones of the actuators per-node controllers drive; the others are recorded
  // as NaN (not measured for anyone).
  std::vector<bool> read(static_cast<size_t>(channels_), false);
  for (const auto& d : s.sc.controllers) {
    if (!d.per_node)
      read.assign(read.size(), true);
    else
      for (int a : d.actuators)
        for (int c : node_channels(s.design, a)) read[static_cast<size_t>(c)] = true;
  }
  for (int i = 0; i < channels_; ++i)
    if (read[static_cast<size_t>(i)]) channels_read_.push_back(i);
  // The sensors node writes the measurement when the scenario has a controller.
  if (!s.sc.controllers.empty())
    reader_ = part.make_reader<dds::RecordBatchSample>(scole::kTopicRecordMeasurement);
}

bool MeasurementTap::wait_for_writers(std::chrono::nanoseconds timeout) {
  if (!reader_) return true;
  return ids_ ? wait_for_member_writers(*reader_, *ids_, from_member_, 1, timeout)
              : reader_->wait_for_writers(1, timeout);
}

bool MeasurementTap::drain(RecordComponent& recorder) {
  if (!reader_) return false;
  buf_.clear();
  from_.clear();
  if (reader_->take_from(buf_, &from_, std::chrono::nanoseconds(0)) == 0) return false;
  // A step recorded already is dropped, one ahead of the next waits for it; a malformed
  // batch gives nothing.
  for (std::size_t j = 0; j < buf_.size(); ++j) {
    auto& b = buf_[j];
    if ((ids_ == nullptr || ids_->vet(from_member_, from_[j])) && b.run_id == run_id_ &&
        lockstep::unpack(b, samples_).empty()) {
      for (const auto& m : samples_) {
        if (m.step < next_ || m.step > last_ || m.values.size() != static_cast<size_t>(channels_) ||
            pending_.count(m.step))
          continue;
        Eigen::VectorXd& y =
            pending_
                .emplace(m.step, Eigen::VectorXd::Constant(
                                     channels_, std::numeric_limits<double>::quiet_NaN()))
                .first->second;
        for (int c : channels_read_) y(c) = m.values[static_cast<size_t>(c)];
      }
    }
    reader_->give_back(std::move(b));
  }
  while (!pending_.empty() && pending_.begin()->first == next_) {
    recorder.add_measurement(next_, pending_.begin()->second);
    pending_.erase(pending_.begin());
    ++next_;
  }
  return true;
}

}  // namespace scole
