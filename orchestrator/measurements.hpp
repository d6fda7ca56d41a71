// The measurements the controllers saw, for the record: the recorder reads the topics the
// sensors node writes (the full measurement when a centralized controller reads it, one topic
// per actuator of a per-node controller with its collocated channels), assembles every
// channel of step k (NaN for a channel no controller reads) and hands complete steps to
// RecordComponent::add_measurement in step order.
//
//   in   scole/measurement              Measurement(k)   when a centralized controller exists
//   in   scole/measurement/<actuator>   Measurement(k)   per actuator of a per-node controller
#pragma once

#include <Eigen/Dense>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dds/transport.hpp"
#include "record.hpp"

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
  // Every topic's reader matched its writer (the sensors), within `timeout`.
  bool wait_for_writers(std::chrono::nanoseconds timeout);

 private:
  struct Topic {
    std::unique_ptr<dds::Reader<dds::MeasurementSample>> reader;
    std::vector<int> channels;  // where its values go in the full vector
    long long last_step = -1;   // the last step taken from it
  };
  std::vector<Topic> topics_;
  std::string run_id_;
  int channels_;
  long long last_;  // the last step measured
  // Step k: the full vector so far and how many topics have filled it.
  std::map<long long, std::pair<Eigen::VectorXd, size_t>> pending_;
  std::vector<dds::MeasurementSample> buf_;
  std::vector<dds::Source> from_;
  distributed::Identities* ids_ = nullptr;
  long long next_ = 0;
};

}  // namespace scole
