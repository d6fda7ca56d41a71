// The run's place on this machine: the DDS domain it holds (a lock file each, so two runs of
// the user never share one) and its entry in the run registry (the user's private directory,
// private_run_dir(), common/paths/paths.hpp), by which `scole swap` and joining components
// find it. docs/security.md, "The run's files", says why each file is handled as it is.
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace scole::distributed {

// A lock file of the registry held (flock) while the object lives, and removed when it goes:
// opened without following a link (created O_EXCL when absent), a regular file of the user's;
// a lock taken on a file its holder removed meanwhile is taken again on the new one.
class HeldLock {
 public:
  // Takes `path`; false when another process holds it.
  bool take(const std::string& path);
  ~HeldLock() { release(); }
  HeldLock() = default;
  HeldLock(const HeldLock&) = delete;
  HeldLock& operator=(const HeldLock&) = delete;
  void release();
  bool held() const { return fd_ >= 0; }
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  std::string path_;
};

// Cyclone DDS's participant indices on one host and domain (config/cyclonedds-*.xml:
// ParticipantIndex auto, MaxAutoParticipantIndex 60): each participant binds the unicast
// ports of the first free one, and a participant finds none once every one is taken.
inline constexpr int kParticipantIndices = 61;
// How many of them are free on domain `d` here: both their ports (7400 + 250 d + 10 + 2 i and
// the next) can be bound now.
int free_participant_indices(int d);

// Holds <registry>/domain-<d>.lock for the run. requested >= 0: that domain, no lock (refused
// with std::invalid_argument when fewer than `needed` participant indices are free on it);
// else the first of 100..149 with `needed` participant indices free here (whatever holds the
// others: another user's runs, or an outsider that bound their ports), that no run of this
// user holds and that no other run on this host claims
// (an abstract unix socket @scole-dds-domain-<d>, held with the lock: it lives as long as the
// process, in the network namespace, the scope of a loopback DDS domain, and names no file);
// when every such claim is taken (by another user's runs, or by someone who took them all),
// the first free of the user's own locks, shared() then true. Throws std::runtime_error when
// the user's runs hold all 50.
class DomainLock {
 public:
  DomainLock(int requested, int needed);
  ~DomainLock();
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  int domain() const { return domain_; }
  bool shared() const { return shared_; }

 private:
  HeldLock lock_;
  int claim_ = -1;
  int domain_ = 0;
  bool shared_ = false;
};

// <registry>/<run_id>.json. Constructing it claims the run id (<run_id>.lock held until the
// run ends): a run of the same id going on here (the lock held, or an entry whose orchestrator
// lives) is refused with std::invalid_argument, before anything is started. write() puts the
// entry whole: a temporary file created O_EXCL in the registry, renamed over <run_id>.json
// (a reader never sees half a file); it adds the orchestrator's pid and its start time
// (/proc/<pid>/stat: a pid used again by another process is told apart) and lease_ms. renew()
// touches it at most every lease / 2 while the run goes on (its modification time is the
// entry's lease). remove() (or the destructor) removes the entry if it is still the one
// written, then the claim.
class RegistryEntry {
 public:
  RegistryEntry(const std::string& run_id, std::chrono::milliseconds lease);
  ~RegistryEntry() { remove(); }
  RegistryEntry(const RegistryEntry&) = delete;
  RegistryEntry& operator=(const RegistryEntry&) = delete;
  void write(nlohmann::json entry);
  // The run key (common/proof/proof.hpp), put whole at <registry>/<run_id>.key (0600, as the
  // entry is) before any member starts: the members started here are given its path, never
  // the key; removed with the entry. The path.
  const std::string& write_key(const std::string& key);
  void renew();
  void remove();
  const std::string& path() const { return path_; }

 private:
  std::string run_id_, dir_, path_;
  std::chrono::milliseconds lease_;
  std::chrono::steady_clock::time_point renewed_{};
  HeldLock claim_;
  int fd_ = -1;  // the entry written, kept open: renewed and recognised by it
  std::string key_path_;
  int key_fd_ = -1;  // the key file, kept open: recognised by it
};

// An entry of the registry whose run is over: its orchestrator's pid is gone (or is another
// process now), or the entry was not renewed for max(3 leases, 3 s) (the orchestrator is
// stopped or hung).
struct StaleEntry {
  std::string run_id, path, reason;
};
// Finds the stale entries of the registry and removes them (one whose run id is claimed by a
// live run is left to it, unless it was not renewed); a file that is not a trusted entry
// (read_private_file()) or not *.json is left alone. Throws std::invalid_argument when the
// registry itself is not private (private_run_dir()).
std::vector<StaleEntry> clean_stale_entries();
// The trusted entries of the registry (read_private_file(), a JSON object with a run id and a
// pid), by file.
std::vector<std::pair<std::string, nlohmann::json>> registry_entries();
// The start time of process `pid` (/proc/<pid>/stat, clock ticks after boot); -1 if none.
long long process_start_time(int pid);

}  // namespace scole::distributed
