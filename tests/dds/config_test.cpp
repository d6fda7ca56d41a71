// The shipped DDS configuration: files found, environment set, Fast DDS defaults applied.
#include "dds/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "dds/fastdds_entities.hpp"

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
