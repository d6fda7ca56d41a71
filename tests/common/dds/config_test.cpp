// The shipped DDS configuration: files found, environment set, Fast DDS defaults applied.
#include "common/dds/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/dds/fastdds_entities.hpp"
#include "common/lockstep/record_batch.hpp"

namespace scole::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

constexpr std::uint32_t kDomain = 154;

TEST(DdsConfig, LoopbackProfileSetsBothVendorsEnvironment) {
  const AppliedConfig applied = apply_config("loopback");
  EXPECT_TRUE(std::filesystem::is_regular_file(applied.cyclone_file)) << applied.cyclone_file;
  EXPECT_TRUE(std::filesystem::is_regular_file(applied.fastdds_file)) << applied.fastdds_file;
  ASSERT_NE(std::getenv("CYCLONEDDS_URI"), nullptr);
  EXPECT_EQ(std::string(std::getenv("CYCLONEDDS_URI")), "file://" + applied.cyclone_file);
  ASSERT_NE(std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"), nullptr);
  EXPECT_EQ(std::string(std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE")), applied.fastdds_file);
  // A second call (e.g. by a library and by main) is harmless.
  EXPECT_NO_THROW(apply_config("loopback"));
}

// The heartbeat period and the NACK suppression must come from the XML default writer
// profile: Fast DDS's own period of 3 s stalls KEEP_ALL writers towards Cyclone readers, and its
// suppression of 0 wakes the event thread at every write.
TEST(DdsConfig, FastDdsDefaultWriterHeartbeatAndNackSuppressionAreTheProfiles) {
  apply_config("loopback");
  load_fastdds_profiles();  // as make_participant does
  auto participant = std::make_shared<fastdds::Participant>(kDomain);
  fastdds::Publisher publisher(participant);
  const fdds::DataWriterQos qos =
      fastdds::reliable_keep_all_writer_qos(publisher, std::chrono::seconds(1));
  const auto& hb = qos.reliable_writer_qos().times.heartbeatPeriod;
  EXPECT_EQ(hb.seconds, 0);
  EXPECT_EQ(hb.nanosec, 50000000u);
  const auto& ns = qos.reliable_writer_qos().times.nackSupressionDuration;
  EXPECT_EQ(ns.seconds, 0);
  EXPECT_EQ(ns.nanosec, 5000000u);
}

// Fast DDS readers must acknowledge at once: the default 5 ms response delay throttles Cyclone
// writers (100 samples of 600 doubles: 43 ms instead of 7 ms).
TEST(DdsConfig, FastDdsDefaultReaderAcknowledgesHeartbeatsAtOnce) {
  apply_config("loopback");
  load_fastdds_profiles();  // as make_participant does
  auto participant = std::make_shared<fastdds::Participant>(kDomain);
  fastdds::Subscriber subscriber(participant);
  const fdds::DataReaderQos qos = fastdds::reliable_keep_all_reader_qos(subscriber);
  const auto& delay = qos.reliable_reader_qos().times.heartbeatResponseDelay;
  EXPECT_EQ(delay.seconds, 0);
  EXPECT_EQ(delay.nanosec, 0u);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The bytes of Cyclone element <name>value B|KiB|MiB</name> in `xml`, or -1 when absent.
long long cyclone_bytes(const std::string& xml, const std::string& name) {
  const std::regex element("<" + name + ">\\s*([0-9]+)\\s*(B|KiB|MiB)\\s*</" + name + ">");
  std::smatch m;
  if (!std::regex_search(xml, m, element)) return -1;
  const long long unit = m[2] == "B" ? 1 : m[2] == "KiB" ? 1024 : 1024 * 1024;
  return std::stoll(m[1]) * unit;
}

// On loopback, a Cyclone sample up to a full record batch goes in one datagram, unfragmented,
// and the receive buffers' chunks are 1 MiB (with unfragmented 16 KB samples and the default
// 128 KiB, a bare ring ran at half its speed: docs/performance.md). The profile for several
// hosts keeps Cyclone's defaults (1344-byte fragments in 14720-byte datagrams), which a
// network of 1500-byte frames carries with less IP fragmentation.
TEST(DdsConfig, CycloneLoopbackSendsARecordBatchUnfragmented) {
  const std::string xml = read_file(apply_config("loopback").cyclone_file);
  const long long message = cyclone_bytes(xml, "MaxMessageSize");
  const long long fragment = cyclone_bytes(xml, "FragmentSize");
  const long long chunk = cyclone_bytes(xml, "ReceiveBufferChunkSize");
  // The batch's doubles, plus its header fields and the CDR encapsulation (well under 1 KiB).
  const long long batch = static_cast<long long>(lockstep::kRecordBatchDoubles * sizeof(double));
  EXPECT_GE(fragment, batch + 1024) << "FragmentSize";
  // The RTPS header and the DATA_FRAG submessage's fit beside a fragment, and a datagram in
  // one UDP payload (65,507 bytes over IPv4).
  EXPECT_GE(message, fragment + 256) << "MaxMessageSize";
  EXPECT_LE(message, 65507) << "MaxMessageSize";
  EXPECT_GE(chunk, 1024 * 1024) << "ReceiveBufferChunkSize";

  const std::string peers = read_file(config_dir() + "/cyclonedds-unicast-peers.xml.in");
  ASSERT_FALSE(peers.empty());
  EXPECT_EQ(cyclone_bytes(peers, "MaxMessageSize"), -1);
  EXPECT_EQ(cyclone_bytes(peers, "FragmentSize"), -1);
}

TEST(DdsConfig, ConfigDirComesFromEnvironmentWhenSet) {
  const std::filesystem::path empty_dir = std::filesystem::temp_directory_path() /
                                          ("scole_dds_config_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(empty_dir);
  ASSERT_EQ(::setenv("SCOLE_CONFIG_DIR", empty_dir.c_str(), 1), 0);
  EXPECT_EQ(config_dir(), empty_dir.string());
  try {
    apply_config("loopback");
    ADD_FAILURE() << "apply_config accepted a directory without the XML files";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cyclonedds-loopback.xml"), std::string::npos) << e.what();
  }
  ::unsetenv("SCOLE_CONFIG_DIR");
  std::filesystem::remove_all(empty_dir);
}

TEST(DdsConfig, UnknownProfileNamesTheMissingFile) {
  try {
    apply_config("no_such_profile");
    ADD_FAILURE() << "apply_config accepted an unknown profile";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_profile"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace scole::dds
