// The measurements the controllers saw, for the record: the recorder reads the measurements the
// sensors node writes (every channel of step k, the sample every controller instance reads),
// in batches (lockstep/record_batch.hpp), and hands each step, in step order, to
// RecordComponent::add_measurement, with NaN for a channel no controller reads.
//
//   in   scole/record/measurement   RecordBatch of Measurement   when the scenario has a controller
#pragma once

#include <Eigen/Dense>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/transport.hpp"
#include "nodes/topics.hpp"
#include "record/record.hpp"

namespace scole::distributed {
class Identities;
}

namespace scole {

class MeasurementTap {
 public:
  MeasurementTap(dds::Participant& part, const RunSetup& s, std::string run_id);
  // From now on only the sensors' samples count (the others are counted against their source).
  void bind(distributed::Identities* ids) { ids_ = ids; }
  // Takes what came; records every complete step in order. Whether anything came.
  bool drain(RecordComponent& recorder);
  long long recorded() const { return next_ - 1; }
  // The reader matched its writer (the sensors), within `timeout`.
  bool wait_for_writers(std::chrono::nanoseconds timeout);

 private:
  std::unique_ptr<dds::Reader<dds::RecordBatchSample>> reader_;  // null: no controller
  std::vector<int> channels_read_;  // the channels some controller reads, recorded
  std::string run_id_;
  int channels_;
  long long last_;                                // the last step measured
  std::map<long long, Eigen::VectorXd> pending_;  // taken steps not recorded yet
  std::vector<dds::RecordBatchSample> buf_;
  std::vector<dds::MeasurementSample> samples_;
  std::vector<dds::Source> from_;
  distributed::Identities* ids_ = nullptr;
  const std::string from_member_ = topic_writers().of(kTopicRecordMeasurement);  // the sensors
  long long next_ = 0;
};

}  // namespace scole
