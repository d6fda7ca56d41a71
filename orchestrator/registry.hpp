// The run's place on this machine: the DDS domain it holds (a lock file each, so two runs
// never share one) and its entry in the run registry (registry_dir(), distributed.hpp), by
// which `scole swap` and joining components find it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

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
// file), removed by remove() or on destruction, whichever comes first.
class RegistryEntry {
 public:
  explicit RegistryEntry(const std::string& run_id);
  ~RegistryEntry() { remove(); }
  RegistryEntry(const RegistryEntry&) = delete;
  RegistryEntry& operator=(const RegistryEntry&) = delete;
  void write(const nlohmann::json& entry);
  void remove();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool written_ = false;
};

}  // namespace scole::distributed
