#include "common/paths/paths.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace scole {

namespace fs = std::filesystem;

std::string exe_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot read /proc/self/exe: " + ec.message());
  return exe.parent_path().string();
}

std::string data_dir() {
  if (const char* env = std::getenv("SCOLE_DATA_DIR"); env && env[0] != '\0') {
    std::error_code ec;
    if (!fs::is_directory(env, ec))
      throw std::runtime_error(std::string("SCOLE_DATA_DIR=") + env + ": no such directory");
    return env;
  }
  const fs::path d = (fs::path(exe_dir()) / ".." / "share" / "scole").lexically_normal();
  std::error_code ec;
  if (fs::is_directory(d, ec)) return d.string();
  if (fs::is_directory(SCOLE_INSTALL_DATA_DIR, ec)) return SCOLE_INSTALL_DATA_DIR;
  throw std::runtime_error("no data directory: neither " + d.string() + " nor " +
                           SCOLE_INSTALL_DATA_DIR + " exists, and SCOLE_DATA_DIR is not set");
}

std::string run_registry_dir() {
  const char* env = std::getenv("SCOLE_RUN_REGISTRY");
  return env && env[0] != '\0' ? env : "/tmp/scole-runs";
}

}  // namespace scole
