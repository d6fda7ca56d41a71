// Internal: one factory per vendor, each defined in that vendor's .cpp. make_participant()
// dispatches to them; application code calls make_participant().
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "dds/transport.hpp"

namespace scole::dds {

std::unique_ptr<Participant> make_cyclone_participant(std::uint32_t domain_id);
std::unique_ptr<Participant> make_fastdds_participant(std::uint32_t domain_id);
std::unique_ptr<Participant> make_inprocess_participant(std::uint32_t domain_id);

// In a Participant implementation: the new_writer/new_reader overrides of sample type T,
// forwarding to the implementation's member templates writer_of<T>(topic, qos) and
// reader_of<T>(topic, qos). Use as SCOLE_DDS_SAMPLE_TYPES(SCOLE_DDS_FORWARD_ENDPOINTS).
#define SCOLE_DDS_FORWARD_ENDPOINTS(T)                                                    \
  std::unique_ptr<Writer<T>> new_writer(const T*, const std::string& topic,               \
                                        const EndpointQos& qos) override {                \
    return writer_of<T>(topic, qos);                                                      \
  }                                                                                       \
  std::unique_ptr<Reader<T>> new_reader(const T*, const std::string& topic,               \
                                        const EndpointQos& qos) override {                \
    return reader_of<T>(topic, qos);                                                      \
  }

}  // namespace scole::dds
