// Applying the shipped DDS XML configuration to a process.
#include "common/dds/config.hpp"

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>

#include "common/paths/paths.hpp"

namespace scole::dds {
namespace {

std::string existing_file(const std::filesystem::path& path, const std::string& profile) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::invalid_argument(
        "DDS config profile '" + profile + "': file " + path.string() +
        " does not exist (config dir: SCOLE_CONFIG_DIR, else the data directory's config/)");
  }
  return std::filesystem::absolute(path).lexically_normal().string();
}

// The Fast DDS profiles file apply_config chose, and the one loaded into the factory.
std::mutex g_fastdds_mutex;
std::string g_fastdds_file, g_fastdds_loaded;

void set_env(const char* name, const std::string& value) {
  if (::setenv(name, value.c_str(), 1) != 0) {
    throw std::runtime_error(std::string("setenv(") + name + ") failed");
  }
}

}  // namespace

std::string config_dir() {
  const char* from_env = std::getenv("SCOLE_CONFIG_DIR");
  if (from_env != nullptr && from_env[0] != '\0') {
    return from_env;
  }
  return data_dir() + "/config";
}

AppliedConfig apply_config(const std::string& profile) {
  return apply_config(profile, config_dir());
}

AppliedConfig apply_config(const std::string& profile, const std::string& config) {
  const std::filesystem::path dir = config;
  AppliedConfig applied;
  applied.cyclone_file = existing_file(dir / ("cyclonedds-" + profile + ".xml"), profile);
  applied.fastdds_file = existing_file(dir / ("fastdds-" + profile + ".xml"), profile);

  set_env("CYCLONEDDS_URI", "file://" + applied.cyclone_file);
  set_env("FASTRTPS_DEFAULT_PROFILES_FILE", applied.fastdds_file);
  std::lock_guard<std::mutex> lock(g_fastdds_mutex);
  g_fastdds_file = applied.fastdds_file;
  return applied;
}

void load_fastdds_profiles() {
  std::lock_guard<std::mutex> lock(g_fastdds_mutex);
  if (g_fastdds_file.empty() || g_fastdds_file == g_fastdds_loaded) return;
  using eprosima::fastdds::dds::DomainParticipantFactory;
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(g_fastdds_file) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("Fast DDS rejected the XML profiles file " + g_fastdds_file);
  }
  g_fastdds_loaded = g_fastdds_file;
}

}  // namespace scole::dds
