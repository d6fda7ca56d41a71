// Launching and reaping the component processes of a distributed run on this machine.
//
// Processes is the one owner of the run's children: it starts them (fork/exec, or /bin/sh for
// a [[launch]] command template), reaps them (wait4: exit status, peak RSS, CPU time) and, when
// it is destroyed with children still running (whatever threw), ends each by PID: SIGTERM, then
// SIGKILL after a bounded wait for its exit, and reaps it. SignalGuard installs the
// orchestrator's SIGINT/SIGTERM handler for the run and restores the previous ones.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/dds/transport.hpp"
#include "run/affinity.hpp"
#include "scenario/roster.hpp"
#include "scenario/scenario.hpp"

namespace scole::distributed {

// A component process this orchestrator started.
struct Child {
  std::string name;
  dds::Vendor vendor = dds::Vendor::Cyclone;
  pid_t pid = -1;
  std::string token;  // --token: its Status's proof is made with it (readiness by it, not by
                      // the pid: a [[launch]] wrapper may fork)
  bool running = false;
  int status = 0;
  long peak_rss_kb = 0;
  double cpu_s = 0;  // user + system
  std::string cpus;  // the CPUs it was bound to (cpu_list); empty: not bound
};

// "killed by signal N" or "exited with status N" for a reaped child.
std::string exit_cause(const Child& c);

// SIGINT and SIGTERM only record the signal for the run's loop (received()); the previous
// handlers are back once the guard is destroyed.
class SignalGuard {
 public:
  SignalGuard();
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;
  static int received();  // 0, or the last signal caught
  void restore();         // the previous handlers back now (the destructor does it too)

 private:
  struct sigaction old_int_ {
  }, old_term_{};
  bool installed_ = true;
};

class Processes {
 public:
  Processes() = default;
  ~Processes();  // SIGTERM, then SIGKILL, every child not reaped yet; reaps each
  Processes(const Processes&) = delete;
  Processes& operator=(const Processes&) = delete;

  // Starts exe with args; the child dies with the orchestrator and ignores SIGINT. With
  // `cpus`, it runs on those CPUs only (set before exec: every thread it makes inherits them;
  // exit 125 if the kernel refuses them). With `input`, its stdin is a pipe holding that text
  // alone (then closed): what it reads there is on no command line and in no file.
  pid_t spawn(const std::string& exe, const std::vector<std::string>& args,
              const cpu_set_t* cpus = nullptr, const std::string* input = nullptr);
  // Reaps `c` if it has exited; returns whether it is still running.
  bool reap(Child& c, bool block = false);
  // SIGKILL and reap, if it still runs.
  void kill(Child& c);
  // SIGKILL (its process group too), if it still runs; not reaped.
  void signal_kill(const Child& c);

 private:
  std::set<pid_t> running_;
};

// A member of the run: a component process the orchestrator expects status from.
struct Member {
  std::string name;       // Status key: plant, sensors, maneuver, actuators, or the instance
  std::string component;  // executable: scole-<component>
  bool controller = false;
  ControllerInstance inst;
  bool joined = false;  // started by someone else (no PID here)
  Child child;
  bool gone = false;  // retired or replaced: no longer expected
  int restarts = 0;
  bool restart_pending = false;
  std::chrono::steady_clock::time_point restart_deadline{};
};

Member controller_member(const ControllerInstance& inst);

// What every process of the run is started with.
struct LaunchConfig {
  std::string scenario_path;  // absolute
  std::string run_id;
  std::string bin_dir;  // where scole-<component> are
  std::string dds_profile;
  int domain = 0;
  std::map<std::string, dds::Vendor> vendors;  // vendors_for()
  long long grant_window = 64;                 // sizes the components' writer histories
  int record_batch = 8;                        // steps a recorded output's batch holds
  std::chrono::milliseconds lease{1000};       // every member's liveliness lease
  std::string key;                             // the run key, on each member's stdin
  dds::Source orchestrator;                    // the orchestrator's participant (--orchestrator)
  std::string secure_dir;                      // a secured run's secure/ (each member gets
                                               // its own folder in it); empty: none
  ChainAffinity affinity;                      // --pin-chain: the chain members on its CPU,
                                               // the maneuver on the rest
};

// Starts a member: as the scenario's [[launch]] entry for it says (a command template, or
// join: someone else starts it), else scole-<component> from bin_dir.
class Launcher {
 public:
  Launcher(const Scenario& sc, LaunchConfig cfg, Processes& procs)
      : sc_(sc), cfg_(std::move(cfg)), procs_(procs) {}
  void start(Member& m) const;

  std::chrono::milliseconds lease() const { return cfg_.lease; }

 private:
  const LaunchEntry* launch_of(const Member& m) const;
  const Scenario& sc_;
  LaunchConfig cfg_;
  Processes& procs_;
  mutable int starts_ = 0;
};

}  // namespace scole::distributed
