#include "registry.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "distributed.hpp"
#include "paths/paths.hpp"

namespace scole::distributed {

std::string registry_dir() { return run_registry_dir(); }

DomainLock::DomainLock(int requested) {
  if (requested >= 0) {
    domain_ = requested;
    return;
  }
  for (int d = 100; d < 150; ++d) {
    const std::string path = "/tmp/scole-dds-domain-" + std::to_string(d) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      fd_ = fd;
      domain_ = d;
      return;
    }
    ::close(fd);
  }
  throw std::runtime_error("no free DDS domain in 100..149 (each run locks one)");
}

DomainLock::~DomainLock() {
  if (fd_ >= 0) ::close(fd_);
}

RegistryEntry::RegistryEntry(const std::string& run_id)
    : path_(registry_dir() + "/" + run_id + ".json") {}

void RegistryEntry::write(const nlohmann::json& entry) {
  std::error_code ec;
  std::filesystem::create_directories(registry_dir(), ec);
  const std::string tmp = path_ + ".tmp";
  std::ofstream reg(tmp);
  reg << entry.dump() << "\n";
  reg.close();
  written_ = true;
  std::filesystem::rename(tmp, path_, ec);
}

void RegistryEntry::remove() {
  if (!written_) return;
  written_ = false;
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

}  // namespace scole::distributed
