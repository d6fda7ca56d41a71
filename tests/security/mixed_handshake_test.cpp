// DDS Security between a Cyclone DDS and a Fast DDS participant, with a run's own material
// (security/secure.hpp): one process, a writer of one vendor under member a's identity and a
// reader of the other under member b's. The Cyclone participant must have the lower GUID (its
// certificate's subject makes it so; secure.cpp, vendor_subject), so that it begins the
// handshake, and the two must authenticate, exchange their keys and deliver samples bit for bit
// under both protection kinds. Run it in a network namespace of its own (ctest does: unshare
// -Urn), DDS domain 44.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "common/dds/config.hpp"
#include "common/dds/transport.hpp"
#include "security/secure.hpp"
#include "tests/common/dds/probe_pattern.hpp"

namespace scole::secure {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr std::uint32_t kDomain = 44;
constexpr std::int64_t kSamples = 50;
constexpr std::size_t kValues = 600;
// A secured pair authenticates within about a second here; a handshake that fails never does.
constexpr auto kMatchTimeout = 20s;
constexpr auto kDataTimeout = 20s;

struct Case {
  dds::Vendor writer, reader;
  Mode mode;
};

std::string case_name(const Case& c) {
  return std::string(dds::to_string(c.writer)) + "_to_" + std::string(dds::to_string(c.reader)) +
         "_" + to_string(c.mode);
}

void PrintTo(const Case& c, std::ostream* os) { *os << case_name(c); }

// The first byte of a participant's GUID prefix: 1, then the subject's hash (DDS Security
// 9.3.3). A Cyclone participant's second bit must be 0 and a Fast DDS one's 1.
bool second_bit(const dds::Participant& p) { return (p.id().prefix[0] & 0x40) != 0; }

class MixedHandshake : public ::testing::TestWithParam<Case> {};

TEST_P(MixedHandshake, AuthenticatesAndDeliversEverySample) {
  const Case c = GetParam();
  dds::apply_config("loopback");
  const std::string name = case_name(c) + "_" + std::to_string(::getpid());
  const std::string topic = "scole_test_secure_" + name;
  char tmpl[] = "/tmp/scole-mixed-handshake-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string dir = std::string(tmpl) + "/secure";
  struct Remove {
    std::string d;
    ~Remove() {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  } remove{tmpl};
  std::map<std::string, Access> access;
  access["a"].publish = {topic};
  access["b"].subscribe = {topic};
  write_run_security(dir, c.mode, static_cast<int>(kDomain), name, access, true);

  const auto t0 = Clock::now();
  auto wp = dds::make_participant(c.writer, kDomain, security_of(dir, "a"));
  auto rp = dds::make_participant(c.reader, kDomain, security_of(dir, "b"));
  EXPECT_EQ(second_bit(*wp), c.writer == dds::Vendor::FastDds) << wp->id().hex();
  EXPECT_EQ(second_bit(*rp), c.reader == dds::Vendor::FastDds) << rp->id().hex();
  auto reader = rp->make_reader<dds::ProbeSample>(topic);
  auto writer = wp->make_writer<dds::ProbeSample>(topic);
  ASSERT_TRUE(writer->wait_for_readers(1, kMatchTimeout)) << "the writer never matched the reader";
  ASSERT_TRUE(reader->wait_for_writers(1, kMatchTimeout)) << "the reader never matched the writer";
  const double match_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  // Sync probes until one arrives (a Cyclone reader drops what came before the writer's first
  // heartbeat: tests/common/dds/probe_roundtrip_test.cpp).
  std::vector<dds::ProbeSample> sync;
  for (std::int64_t attempt = 1; sync.empty(); ++attempt) {
    ASSERT_TRUE(Clock::now() - t0 < kMatchTimeout + kDataTimeout) << "no sync probe arrived";
    writer->write(dds::test::make_probe_sample(name, -attempt, kValues));
    reader->take(sync, 100ms);
  }
  std::vector<dds::ProbeSample> sent;
  for (std::int64_t k = 0; k < kSamples; ++k)
    sent.push_back(dds::test::make_probe_sample(name, k, kValues));
  for (const auto& s : sent) writer->write(s);
  std::vector<dds::ProbeSample> received;
  const auto deadline = Clock::now() + kDataTimeout;
  while (received.size() < sent.size() && Clock::now() < deadline) {
    reader->take(received, deadline - Clock::now());
    while (!received.empty() && received.front().step < 0) received.erase(received.begin());
  }
  ASSERT_EQ(received.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i)
    ASSERT_TRUE(received[i] == sent[i]) << "sample " << i << " differs";
  std::cout << case_name(c) << ": matched in " << match_ms << " ms; writer " << wp->id().hex()
            << ", reader " << rp->id().hex() << "\n";
}

INSTANTIATE_TEST_SUITE_P(
    Secure, MixedHandshake,
    ::testing::Values(Case{dds::Vendor::Cyclone, dds::Vendor::FastDds, Mode::Sign},
                      Case{dds::Vendor::FastDds, dds::Vendor::Cyclone, Mode::Sign},
                      Case{dds::Vendor::Cyclone, dds::Vendor::FastDds, Mode::Encrypt},
                      Case{dds::Vendor::FastDds, dds::Vendor::Cyclone, Mode::Encrypt}),
    [](const ::testing::TestParamInfo<Case>& info) { return case_name(info.param); });

}  // namespace
}  // namespace scole::secure
