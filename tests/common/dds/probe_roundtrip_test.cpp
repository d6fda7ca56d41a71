// One process, two participants: a Probe writer of one vendor and a reader of the same or the
// other vendor. Once a first probe got through, 100 samples of 600 doubles must arrive bit for
// bit and in order. A Cyclone reader drops what a writer sent before the reader had the
// writer's first heartbeat (ros2/rmw_cyclonedds#367; seen here: 73 of 100 from a Fast DDS
// writer written right after both sides matched, on a loaded machine), so the writer first
// sends sync probes (negative steps) until one arrives, as a lockstep member's first write
// waits for the ready handshake and the first grant.
// Each case runs in its own DDS domain (150..153; the in-process bus 179) with its own topic
// and run_id.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "common/dds/config.hpp"
#include "common/dds/transport.hpp"
#include "tests/common/dds/probe_pattern.hpp"

namespace scole::dds {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr std::int64_t kSamples = 100;
constexpr std::size_t kValues = 600;
constexpr auto kDiscoveryTimeout = 20s;
constexpr auto kDataTimeout = 20s;

struct Case {
  Vendor writer;
  Vendor reader;
  std::uint32_t domain_id;
};

std::string case_name(const Case& c) {
  return std::string(to_string(c.writer)) + "_to_" + std::string(to_string(c.reader));
}

void PrintTo(const Case& c, std::ostream* os) { *os << case_name(c); }

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

class ProbeRoundtrip : public ::testing::TestWithParam<Case> {};

TEST_P(ProbeRoundtrip, EverySampleArrivesExactlyAndInOrder) {
  const Case c = GetParam();
  apply_config("loopback");
  const std::string name = case_name(c) + "_" + std::to_string(::getpid());
  const std::string topic = "scole_test_probe_" + name;
  const std::string run_id = "run_" + name;

  const auto t0 = Clock::now();
  auto writer_participant = make_participant(c.writer, c.domain_id);
  auto reader_participant = make_participant(c.reader, c.domain_id);
  auto reader = reader_participant->make_reader<ProbeSample>(topic);
  auto writer = writer_participant->make_writer<ProbeSample>(topic);

  // Handshake: both sides must see the match. A writer-side match alone is not enough for a
  // VOLATILE reader that has not yet matched the writer.
  ASSERT_TRUE(writer->wait_for_readers(1, kDiscoveryTimeout)) << "writer never matched the reader";
  ASSERT_TRUE(reader->wait_for_writers(1, kDiscoveryTimeout)) << "reader never matched the writer";
  const double discovery_ms = ms_since(t0);
  std::vector<ProbeSample> sync;
  for (std::int64_t attempt = 1; sync.empty(); ++attempt) {
    ASSERT_TRUE(Clock::now() - t0 < kDiscoveryTimeout) << "no sync probe arrived";
    writer->write(test::make_probe_sample(run_id, -attempt, kValues));
    reader->take(sync, 100ms);
  }

  std::vector<ProbeSample> sent;
  for (std::int64_t k = 0; k < kSamples; ++k) {
    sent.push_back(test::make_probe_sample(run_id, k, kValues));
  }
  const auto t1 = Clock::now();
  for (const ProbeSample& s : sent) {
    writer->write(s);
  }

  std::vector<ProbeSample> received;
  const auto deadline = Clock::now() + kDataTimeout;
  while (received.size() < sent.size() && Clock::now() < deadline) {
    reader->take(received, deadline - Clock::now());
    // Sync probes still in flight (a later one than the first to arrive) are not counted.
    while (!received.empty() && received.front().step < 0) received.erase(received.begin());
  }
  const double transfer_ms = ms_since(t1);
  EXPECT_TRUE(writer->wait_for_acknowledgments(10s));

  ASSERT_EQ(received.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    ASSERT_EQ(received[i].step, sent[i].step) << "out of order at index " << i;
    ASSERT_TRUE(received[i] == sent[i]) << "payload differs at step " << sent[i].step;
  }
  std::cout << case_name(c) << ": discovery " << discovery_ms << " ms, " << kSamples << " x "
            << kValues << " doubles in " << transfer_ms << " ms\n";
  RecordProperty("discovery_ms", std::to_string(discovery_ms));
  RecordProperty("transfer_ms", std::to_string(transfer_ms));
}

INSTANTIATE_TEST_SUITE_P(InProcess, ProbeRoundtrip,
                         ::testing::Values(Case{Vendor::Cyclone, Vendor::Cyclone, 150},
                                           Case{Vendor::FastDds, Vendor::FastDds, 151},
                                           Case{Vendor::Cyclone, Vendor::FastDds, 152},
                                           Case{Vendor::FastDds, Vendor::Cyclone, 153},
                                           Case{Vendor::InProcess, Vendor::InProcess, 179}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return case_name(info.param);
                         });

}  // namespace
}  // namespace scole::dds
