// Internal: one factory per vendor, each defined in that vendor's .cpp. make_participant()
// dispatches to them; application code calls make_participant().
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "common/dds/transport.hpp"

namespace scole::dds {

std::unique_ptr<Participant> make_cyclone_participant(std::uint32_t domain_id,
                                                      const Security& security = {},
                                                      std::chrono::nanoseconds lease = {});
std::unique_ptr<Participant> make_fastdds_participant(std::uint32_t domain_id,
                                                      const Security& security = {},
                                                      std::chrono::nanoseconds lease = {});
std::unique_ptr<Participant> make_inprocess_participant(std::uint32_t domain_id);

// The part every vendor's Participant shares: its vendor and domain, and the new_writer /
// new_reader override of every sample type, forwarding to Impl's member templates
// writer_of<T>(topic, qos) and reader_of<T>(topic, qos) (Impl befriends ParticipantOf).
template <class Impl>
class ParticipantOf : public Participant {
 public:
  ParticipantOf(Vendor vendor, std::uint32_t domain_id) : vendor_(vendor), domain_id_(domain_id) {}
  Vendor vendor() const override { return vendor_; }
  std::uint32_t domain_id() const override { return domain_id_; }

 protected:
#define SCOLE_DDS_FORWARD_ENDPOINTS(T)                                      \
  std::unique_ptr<Writer<T>> new_writer(const T*, const std::string& topic, \
                                        const EndpointQos& qos) override {  \
    return static_cast<Impl*>(this)->template writer_of<T>(topic, qos);     \
  }                                                                         \
  std::unique_ptr<Reader<T>> new_reader(const T*, const std::string& topic, \
                                        const EndpointQos& qos) override {  \
    return static_cast<Impl*>(this)->template reader_of<T>(topic, qos);     \
  }
  SCOLE_DDS_SAMPLE_TYPES(SCOLE_DDS_FORWARD_ENDPOINTS)
#undef SCOLE_DDS_FORWARD_ENDPOINTS

 private:
  Vendor vendor_;
  std::uint32_t domain_id_;
};

}  // namespace scole::dds
