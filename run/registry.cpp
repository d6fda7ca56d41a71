#include "run/registry.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/paths/paths.hpp"
#include "run/distributed.hpp"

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

RegistryEntry::RegistryEntry(const std::string& run_id, std::chrono::milliseconds lease)
    : path_(registry_dir() + "/" + run_id + ".json"), lease_(lease) {}

void RegistryEntry::write(nlohmann::json entry) {
  entry["pid"] = ::getpid();
  entry["pid_start"] = process_start_time(::getpid());
  entry["lease_ms"] = lease_.count();
  renewed_ = std::chrono::steady_clock::now();
  std::error_code ec;
  std::filesystem::create_directories(registry_dir(), ec);
  const std::string tmp = path_ + ".tmp";
  std::ofstream reg(tmp);
  reg << entry.dump() << "\n";
  reg.close();
  written_ = true;
  std::filesystem::rename(tmp, path_, ec);
}

void RegistryEntry::renew() {
  if (!written_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - renewed_ < lease_ / 2) return;
  renewed_ = now;
  std::error_code ec;
  std::filesystem::last_write_time(path_, std::filesystem::file_time_type::clock::now(), ec);
}

long long process_start_time(int pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!pid || !std::getline(f, line)) return -1;
  // The command name (field 2) is in parentheses and may hold spaces: count from its end.
  const auto close = line.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  for (int i = 3; i < 22 && rest >> field; ++i) {
  }
  long long start = -1;
  rest >> start;
  return start;
}

std::vector<StaleEntry> clean_stale_entries() {
  namespace fs = std::filesystem;
  std::vector<StaleEntry> removed;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(registry_dir(), ec)) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const std::exception&) {
      continue;  // being written (the rename is atomic: not ours), or not an entry
    }
    if (!j.is_object() || !j.contains("pid") || !j["pid"].is_number_integer()) continue;
    const int pid = j["pid"].get<int>();
    const long long start = j.value("pid_start", -1LL);
    const long long lease_ms = j.value("lease_ms", 1000LL);
    std::string reason;
    if (pid <= 0 || (::kill(pid, 0) != 0 && errno == ESRCH)) {
      reason = "its orchestrator (pid " + std::to_string(pid) + ") is gone";
    } else if (start >= 0 && process_start_time(pid) != start) {
      reason = "its orchestrator (pid " + std::to_string(pid) +
               ") is gone (the pid is another process's now)";
    } else {
      const auto age = fs::file_time_type::clock::now() - fs::last_write_time(e.path(), ec);
      const auto limit = std::chrono::milliseconds(std::max<long long>(3 * lease_ms, 3000));
      if (!ec && age > limit)
        reason =
            "its orchestrator (pid " + std::to_string(pid) + ") did not renew it in " +
            std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(age).count()) +
            " ms (lease " + std::to_string(lease_ms) + " ms: stopped or hung)";
    }
    if (reason.empty()) continue;
    fs::remove(e.path(), ec);
    removed.push_back({j.value("run_id", e.path().stem().string()), e.path().string(), reason});
  }
  return removed;
}

void RegistryEntry::remove() {
  if (!written_) return;
  written_ = false;
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

}  // namespace scole::distributed
