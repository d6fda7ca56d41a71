// The CPUs of a run's processes on this machine (scole run --pin-chain CPU).
//
// A lock-stepped step is serial: the plant, the sensors, the controllers and the actuators
// work one after the other, each woken by the one before. On a small machine they go faster
// on one CPU (a hand-off to a thread on the same CPU needs no wake-up of another), while the
// work off the chain (the orchestrator, which records, and the maneuver, which runs ahead)
// goes on the others. Pinning suits a run alone on its machine: two pinned runs, or a run
// beside other work, share the chain's CPU.
#pragma once

#include <sched.h>

#include <string>

namespace scole::distributed {

struct ChainAffinity {
  int cpu = -1;       // the chain's CPU; -1: nothing is pinned
  cpu_set_t chain{};  // {cpu}
  cpu_set_t rest{};   // the CPUs this process may use, but cpu
  cpu_set_t all{};    // the CPUs this process may use
  bool enabled() const { return cpu >= 0; }
};

// -1: none. Else `cpu` must be one of the CPUs this process may use (sched_getaffinity), and
// it must have another for the rest; std::invalid_argument "--pin-chain N: ..." otherwise.
ChainAffinity chain_affinity(int cpu);

// Binds every thread of this process (each task of /proc/self/task) to `set`; threads made
// later inherit it from the thread that makes them. Throws std::runtime_error naming the
// thread the kernel refused.
void bind_process(const cpu_set_t& set);

// Binds this process's threads to `a.rest` (bind_process) for its lifetime, and gives them
// back `a.all` (the CPUs the process could use when `a` was made) when it goes, best effort.
// Nothing when !a.enabled().
class ProcessBinding {
 public:
  explicit ProcessBinding(const ChainAffinity& a);
  ~ProcessBinding();
  ProcessBinding(const ProcessBinding&) = delete;
  ProcessBinding& operator=(const ProcessBinding&) = delete;

 private:
  const ChainAffinity a_;
};

// The CPUs of `set` as the kernel lists them ("0", "0-1", "0,2-3").
std::string cpu_list(const cpu_set_t& set);

}  // namespace scole::distributed
