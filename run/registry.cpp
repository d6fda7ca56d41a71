#include "run/registry.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/paths/paths.hpp"
#include "run/distributed.hpp"

namespace scole::distributed {

std::string registry_dir() { return run_registry_dir(); }

namespace {

std::string errno_text() { return std::strerror(errno); }

// `path` in the registry, opened read-write without following a link: created O_EXCL (0600)
// when absent, else the file there, which must be a regular file of the user's. Throws
// std::invalid_argument naming it otherwise.
int open_private(const std::string& path) {
  for (int tries = 0; tries < 8; ++tries) {
    int fd = ::open(path.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0 && errno == ENOENT) {
      fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
      if (fd < 0 && errno == EEXIST) continue;  // made by another at the same time
    }
    if (fd < 0) {
      if (errno == ELOOP) throw std::invalid_argument(path + ": a symlink (not followed)");
      throw std::invalid_argument(path + ": " + errno_text());
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_uid != ::geteuid()) {
      ::close(fd);
      throw std::invalid_argument(path + ": not a regular file of this user's");
    }
    return fd;
  }
  throw std::invalid_argument(path + ": created and removed again and again");
}

bool same_file(int fd, const std::string& path) {
  struct stat a {
  }, b{};
  return ::fstat(fd, &a) == 0 && ::lstat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
         a.st_ino == b.st_ino;
}

// The host-wide claim of DDS domain `d` (see DomainLock): a bound abstract socket, or -1 when
// another process holds it. -2: this host has no abstract sockets to claim with.
int claim_on_host(int d) {
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -2;
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  const std::string name = "scole-dds-domain-" + std::to_string(d);
  std::memcpy(a.sun_path + 1, name.data(), name.size());  // sun_path[0] = 0: abstract
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), len) == 0) return fd;
  const int err = errno;
  ::close(fd);
  return err == EADDRINUSE ? -1 : -2;
}

// The pid written in a run id's lock by its holder; 0 if none.
long read_pid(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  return n > 0 ? std::strtol(buf, nullptr, 10) : 0;
}

}  // namespace

bool HeldLock::take(const std::string& path) {
  release();
  for (;;) {
    const int fd = open_private(path);
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      return false;
    }
    // Its holder removes it as it ends: a lock taken on the file it removed is no lock.
    if (same_file(fd, path)) {
      fd_ = fd;
      path_ = path;
      return true;
    }
    ::close(fd);
  }
}

void HeldLock::release() {
  if (fd_ < 0) return;
  if (same_file(fd_, path_)) ::unlink(path_.c_str());
  ::close(fd_);
  fd_ = -1;
}

int free_participant_indices(int d) {
  int free = 0;
  for (int i = 0; i < kParticipantIndices; ++i) {
    bool both = true;
    for (int port : {7400 + 250 * d + 10 + 2 * i, 7400 + 250 * d + 11 + 2 * i}) {
      const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(static_cast<std::uint16_t>(port));
      a.sin_addr.s_addr = htonl(INADDR_ANY);
      both = both && fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
      if (fd >= 0) ::close(fd);
    }
    free += both ? 1 : 0;
  }
  return free;
}

DomainLock::DomainLock(int requested, int needed) {
  if (requested >= 0) {
    const int free = free_participant_indices(requested);
    if (free < needed)
      throw std::invalid_argument(
          "--domain " + std::to_string(requested) + ": " + std::to_string(free) + " of the " +
          std::to_string(kParticipantIndices) +
          " DDS participant indices of this host are free on it (other processes hold their "
          "ports, 7400 + 250 d + 10 + 2 i and the next); the run needs " +
          std::to_string(needed) + ": give another --domain, or leave it to scole run");
    domain_ = requested;
    return;
  }
  const std::string dir = private_run_dir(true);
  // First a domain free of the user's runs and claimed by no other run on this host; failing
  // that, one free of the user's runs alone.
  for (int pass = 0; pass < 2; ++pass)
    for (int d = 100; d < 150; ++d) {
      if (!lock_.take(dir + "/domain-" + std::to_string(d) + ".lock")) continue;
      // Too few participant indices left by whatever holds their ports (an outsider may bind
      // them all): Cyclone DDS could not make the run's participants there.
      if (free_participant_indices(d) < needed) {
        lock_.release();
        continue;
      }
      const int claim = pass == 0 ? claim_on_host(d) : -2;
      if (claim == -1) {
        lock_.release();
        continue;
      }
      claim_ = claim;
      domain_ = d;
      shared_ = pass == 1;
      return;
    }
  throw std::runtime_error("no free DDS domain in 100..149: this user's runs hold the others (" +
                           dir +
                           "/domain-*.lock), or other processes hold the ports of their "
                           "DDS participant indices (the run needs " +
                           std::to_string(needed) + ")");
}

DomainLock::~DomainLock() {
  if (claim_ >= 0) ::close(claim_);
}

RegistryEntry::RegistryEntry(const std::string& run_id, std::chrono::milliseconds lease)
    : run_id_(checked_run_id(run_id, "run id")),
      dir_(private_run_dir(true)),
      path_(dir_ + "/" + run_id + ".json"),
      lease_(lease) {
  const std::string lock = dir_ + "/" + run_id + ".lock";
  const std::string taken = "run id '" + run_id + "' is taken: a run of that id is going on here";
  if (!claim_.take(lock)) {
    const int fd = ::open(lock.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
    const long pid = fd >= 0 ? read_pid(fd) : 0;
    if (fd >= 0) ::close(fd);
    throw std::invalid_argument(
        taken + " (" + lock + " is held" +
        (pid > 0 ? " by its orchestrator, pid " + std::to_string(pid) : std::string()) +
        "); give another --run-id, or wait for it to end");
  }
  // An entry of that id whose orchestrator lives, though it holds no claim (a scole from
  // before the claims). One that is not a trusted entry is written over.
  nlohmann::json j;
  try {
    if (const auto text = read_private_file(path_))
      j = nlohmann::json::parse(*text, nullptr, false);
  } catch (const std::invalid_argument&) {
  }
  if (j.is_object() && j.contains("pid") && j["pid"].is_number_integer()) {
    const int pid = j["pid"].get<int>();
    const long long start = j.value("pid_start", -1LL);
    if (pid > 0 && ::kill(pid, 0) == 0 && (start < 0 || process_start_time(pid) == start)) {
      claim_.release();
      throw std::invalid_argument(taken + " (" + path_ + ": its orchestrator, pid " +
                                  std::to_string(pid) +
                                  ", lives); give another --run-id, or wait for it to end");
    }
  }
  // The pid in the claim names its holder in a second run's message (nothing else reads it).
  const std::string pid = std::to_string(::getpid()) + "\n";
  [[maybe_unused]] const ssize_t put =
      ::ftruncate(claim_.fd(), 0) == 0 ? ::pwrite(claim_.fd(), pid.data(), pid.size(), 0) : -1;
}

namespace {
// `text` put whole at `path`: written to `path`.tmp (created O_EXCL, 0600, not following a
// link; not *.json, so readers skip it; its name is ours while we hold the run id's claim, and
// one left by a killed orchestrator of the same id goes first), then renamed over `path` (a
// reader never sees half a file). The file's descriptor, open.
int put_whole(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  int fd = -1;
  for (int tries = 0; fd < 0 && tries < 2; ++tries) {
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd < 0 && errno == EEXIST) ::unlink(tmp.c_str());
  }
  if (fd < 0) throw std::runtime_error("cannot create " + tmp + ": " + errno_text());
  size_t put = 0;
  while (put < text.size()) {
    const ssize_t n = ::write(fd, text.data() + put, text.size() - put);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = errno_text();
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error("cannot write " + tmp + ": " + why);
    }
    put += static_cast<size_t>(n);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = errno_text();
    ::close(fd);
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + why);
  }
  return fd;
}
}  // namespace

void RegistryEntry::write(nlohmann::json entry) {
  entry["pid"] = ::getpid();
  entry["pid_start"] = process_start_time(::getpid());
  entry["lease_ms"] = lease_.count();
  renewed_ = std::chrono::steady_clock::now();
  const int fd = put_whole(path_, entry.dump() + "\n");
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

const std::string& RegistryEntry::write_key(const std::string& key) {
  key_path_ = dir_ + "/" + run_id_ + ".key";
  if (key_fd_ >= 0) ::close(key_fd_);
  key_fd_ = put_whole(key_path_, key + "\n");
  return key_path_;
}

void RegistryEntry::renew() {
  if (fd_ < 0) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - renewed_ < lease_ / 2) return;
  renewed_ = now;
  ::futimens(fd_, nullptr);
}

void RegistryEntry::remove() {
  if (key_fd_ >= 0) {
    if (same_file(key_fd_, key_path_)) ::unlink(key_path_.c_str());
    ::close(key_fd_);
    key_fd_ = -1;
  }
  if (fd_ >= 0) {
    if (same_file(fd_, path_)) ::unlink(path_.c_str());
    ::close(fd_);
    fd_ = -1;
  }
  claim_.release();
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

std::vector<std::pair<std::string, nlohmann::json>> registry_entries() {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, nlohmann::json>> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(private_run_dir(false), ec)) {
    if (e.path().extension() != ".json") continue;
    nlohmann::json j;
    try {
      const auto text = read_private_file(e.path().string());
      if (!text) continue;  // removed meanwhile
      j = nlohmann::json::parse(*text);
    } catch (const std::exception&) {
      continue;  // not ours (another user's, a link, writable by others), or not an entry
    }
    if (j.is_object() && j.contains("run_id") && j["run_id"].is_string() && j.contains("pid") &&
        j["pid"].is_number_integer())
      found.emplace_back(e.path().string(), std::move(j));
  }
  return found;
}

std::vector<StaleEntry> clean_stale_entries() {
  namespace fs = std::filesystem;
  std::vector<StaleEntry> removed;
  const std::string dir = private_run_dir(false);
  std::error_code ec;
  for (const auto& [path, j] : registry_entries()) {
    const int pid = j["pid"].get<int>();
    const long long start = j.value("pid_start", -1LL);
    const long long lease_ms = j.value("lease_ms", 1000LL);
    std::string reason;
    bool unrenewed = false;
    if (pid <= 0 || (::kill(pid, 0) != 0 && errno == ESRCH)) {
      reason = "its orchestrator (pid " + std::to_string(pid) + ") is gone";
    } else if (start >= 0 && process_start_time(pid) != start) {
      reason = "its orchestrator (pid " + std::to_string(pid) +
               ") is gone (the pid is another process's now)";
    } else {
      const auto age = fs::file_time_type::clock::now() - fs::last_write_time(path, ec);
      const auto limit = std::chrono::milliseconds(std::max<long long>(3 * lease_ms, 3000));
      unrenewed = !ec && age > limit;
      if (unrenewed)
        reason =
            "its orchestrator (pid " + std::to_string(pid) + ") did not renew it in " +
            std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(age).count()) +
            " ms (lease " + std::to_string(lease_ms) + " ms: stopped or hung)";
    }
    if (reason.empty()) continue;
    // A run of that id starting now holds its claim and writes its entry over this one: leave
    // it. One not renewed goes all the same (its holder is the stopped orchestrator).
    const std::string stem = fs::path(path).stem().string();
    HeldLock claim;
    if (!claim.take(dir + "/" + stem + ".lock") && !unrenewed) continue;
    fs::remove(path, ec);
    fs::remove(dir + "/" + stem + ".key", ec);  // its run key, which no process needs now
    removed.push_back({j.value("run_id", stem), path, reason});
  }
  return removed;
}

}  // namespace scole::distributed
