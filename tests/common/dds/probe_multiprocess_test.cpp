// Two processes: a dds_probe_peer writer of one vendor and a dds_probe_peer reader of the same
// or the other vendor, over loopback UDP. The test process holds no DDS entity: it relays the
// ready handshake (reader matched -> READY, writer matched -> MATCHED, then GO to the writer),
// checks both report OK (the writer's OK means every sample was acknowledged), then lets the
// reader go (DONE). Children are killed by PID if anything goes wrong.
// Each case runs in its own DDS domain (160..163) with its own topic and run_id.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "tests/common/dds/probe_peer_process.hpp"

#ifndef SCOLE_DDS_PROBE_PEER
#error "SCOLE_DDS_PROBE_PEER (path of the dds_probe_peer executable) must be defined"
#endif

namespace scole::dds {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr auto kStepTimeout = 25s;  // each child gives up after 20 s itself

struct Case {
  const char* writer;
  const char* reader;
  std::uint32_t domain_id;
};

std::string case_name(const Case& c) { return std::string(c.writer) + "_to_" + c.reader; }

void PrintTo(const Case& c, std::ostream* os) { *os << case_name(c); }

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

class ProbeMultiprocess : public ::testing::TestWithParam<Case> {};

TEST_P(ProbeMultiprocess, EverySampleArrivesExactlyAndInOrder) {
  const Case c = GetParam();
  const std::string name = case_name(c) + "_" + std::to_string(::getpid());
  const std::vector<std::string> common = {"--domain", std::to_string(c.domain_id),
                                           "--topic",  "scole_test_probe_mp_" + name,
                                           "--run-id", "run_mp_" + name,
                                           "--count",  "100",
                                           "--values", "600"};
  auto args = [&](const char* role, const char* vendor) {
    std::vector<std::string> a = {"--role", role, "--vendor", vendor};
    a.insert(a.end(), common.begin(), common.end());
    return a;
  };

  const auto t0 = Clock::now();
  test::PeerProcess reader(SCOLE_DDS_PROBE_PEER, args("read", c.reader));
  test::PeerProcess writer(SCOLE_DDS_PROBE_PEER, args("write", c.writer));

  ASSERT_EQ(reader.read_line(kStepTimeout), "READY");
  ASSERT_EQ(writer.read_line(kStepTimeout), "MATCHED");
  const double handshake_ms = ms_since(t0);
  const auto t1 = Clock::now();
  writer.write_line("GO");
  EXPECT_EQ(reader.read_line(kStepTimeout), "OK 100");
  const double data_ms = ms_since(t1);
  EXPECT_EQ(writer.read_line(kStepTimeout), "OK 100");
  const double acked_ms = ms_since(t1);
  reader.write_line("DONE");
  EXPECT_EQ(writer.wait_exit(kStepTimeout), 0);
  EXPECT_EQ(reader.wait_exit(kStepTimeout), 0);

  std::cout << case_name(c) << ": start + discovery " << handshake_ms
            << " ms, 100 x 600 doubles received in " << data_ms << " ms, acknowledged in "
            << acked_ms << " ms\n";
  RecordProperty("handshake_ms", std::to_string(handshake_ms));
  RecordProperty("data_ms", std::to_string(data_ms));
  RecordProperty("acked_ms", std::to_string(acked_ms));
}

INSTANTIATE_TEST_SUITE_P(
    TwoProcesses, ProbeMultiprocess,
    ::testing::Values(Case{"cyclone", "cyclone", 160}, Case{"fastdds", "fastdds", 161},
                      Case{"cyclone", "fastdds", 162}, Case{"fastdds", "cyclone", 163}),
    [](const ::testing::TestParamInfo<Case>& info) { return case_name(info.param); });

}  // namespace
}  // namespace scole::dds
