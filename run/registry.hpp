// The run's place on this machine: the DDS domain it holds (a lock file each, so two runs
// never share one) and its entry in the run registry (registry_dir(), distributed.hpp), by
// which `scole swap` and joining components find it.
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace scole::distributed {

// Holds /tmp/scole-dds-domain-<d>.lock (flock) for the run. requested >= 0: that domain, no
// lock; else the first free of 100..149 (throws std::runtime_error if none is).
class DomainLock {
 public:
  explicit DomainLock(int requested);
  ~DomainLock();
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  int domain() const { return domain_; }

 private:
  int fd_ = -1;
  int domain_ = 0;
};

// <registry_dir()>/<run_id>.json: written whole then renamed (a reader never sees half a
// file), removed by remove() or on destruction, whichever comes first. write() adds the
// orchestrator's pid and its start time (/proc/<pid>/stat: a pid used again by another
// process is told apart) and lease_ms; renew() touches the file at most every lease / 2 while
// the run goes on (its modification time is the entry's lease).
class RegistryEntry {
 public:
  RegistryEntry(const std::string& run_id, std::chrono::milliseconds lease);
  ~RegistryEntry() { remove(); }
  RegistryEntry(const RegistryEntry&) = delete;
  RegistryEntry& operator=(const RegistryEntry&) = delete;
  void write(nlohmann::json entry);
  void renew();
  void remove();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::chrono::milliseconds lease_;
  std::chrono::steady_clock::time_point renewed_{};
  bool written_ = false;
};

// An entry of the registry whose run is over: its orchestrator's pid is gone (or is another
// process now), or the entry was not renewed for max(3 leases, 3 s) (the orchestrator is
// stopped or hung).
struct StaleEntry {
  std::string run_id, path, reason;
};
// Finds the stale entries of the registry (registry_dir()) and removes them; unreadable
// files other than *.json are left alone.
std::vector<StaleEntry> clean_stale_entries();
// The start time of process `pid` (/proc/<pid>/stat, clock ticks after boot); -1 if none.
long long process_start_time(int pid);

}  // namespace scole::distributed
