#include "distributed.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "components.hpp"
#include "dds/config.hpp"
#include "lockstep/lockstep.hpp"
#include "processes.hpp"

namespace scole::distributed {

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

std::string self_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

// A component process this orchestrator started.
struct Child {
  std::string name;
  dds::Vendor vendor = dds::Vendor::Cyclone;
  pid_t pid = -1;
  bool running = false;
  int status = 0;
  long peak_rss_kb = 0;
  double cpu_s = 0;  // user + system
};

pid_t spawn(const std::string& exe, const std::vector<std::string>& args) {
  std::vector<std::string> storage{exe};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Only async-signal-safe calls until exec. The child dies with the orchestrator.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(126);
    ::signal(SIGINT, SIG_IGN);  // a terminal's ^C reaches the orchestrator, which ends us
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// Reaps `c` if it has exited (wait4 gives its peak RSS); returns whether it is still running.
bool reap(Child& c, bool block = false) {
  if (!c.running) return false;
  rusage ru{};
  int st = 0;
  const pid_t r = ::wait4(c.pid, &st, block ? 0 : WNOHANG, &ru);
  if (r == c.pid) {
    c.running = false;
    c.status = st;
    c.peak_rss_kb = ru.ru_maxrss;
    c.cpu_s = ru.ru_utime.tv_sec + ru.ru_stime.tv_sec +
              1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  }
  return c.running;
}

// Holds /tmp/scole-dds-domain-<d>.lock (flock) for the run: two runs never share a domain.
class DomainLock {
 public:
  explicit DomainLock(int requested) {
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
  ~DomainLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  int domain() const { return domain_; }

 private:
  int fd_ = -1;
  int domain_ = 0;
};

class ProgressBar {
 public:
  ProgressBar(bool on, long long total) : on_(on && ::isatty(STDERR_FILENO)), total_(total) {}
  void show(long long k) {
    if (!on_ || total_ <= 0) return;
    const int pct = static_cast<int>(100 * k / total_);
    if (pct == last_) return;
    last_ = pct;
    char bar[41];
    const int n = pct * 40 / 100;
    for (int i = 0; i < 40; ++i) bar[i] = i < n ? '#' : '.';
    bar[40] = '\0';
    std::fprintf(stderr, "\r[%s] %3d%% step %lld/%lld", bar, pct, k, total_);
    std::fflush(stderr);
  }
  void done() {
    if (on_ && last_ >= 0) std::fprintf(stderr, "\n");
  }

 private:
  bool on_;
  long long total_;
  int last_ = -1;
};

}  // namespace

std::map<std::string, dds::Vendor> vendors_for(const std::string& dds) {
  std::map<std::string, dds::Vendor> v;
  const auto C = dds::Vendor::Cyclone, F = dds::Vendor::FastDds;
  if (dds == "cyclone" || dds == "fastdds") {
    const auto x = dds == "cyclone" ? C : F;
    v = {{"orchestrator", x}, {"plant", x},    {"sensors", x},
         {"controller", x},   {"maneuver", x}, {"actuators", x}};
  } else if (dds == "mixed") {
    v = {{"orchestrator", C}, {"plant", C},    {"sensors", C},
         {"controller", F},   {"maneuver", F}, {"actuators", F}};
  } else {
    throw std::invalid_argument("--dds " + dds + ": expected cyclone, fastdds or mixed");
  }
  return v;
}

nlohmann::json run_distributed(const Options& o) {
  const auto wall0 = Clock::now();
  const auto vendors = vendors_for(o.dds);
  if (o.grant_window < 1) throw std::invalid_argument("grant window: expected >= 1");
  const std::string scenario_path = std::filesystem::absolute(o.scenario_path).string();
  const Scenario sc = load_for_run(scenario_path, o.steps);
  const RunSetup setup = make_setup(sc);
  const std::string bin = o.bin_dir.empty() ? self_dir() : o.bin_dir;
  for (const char* c : kComponents) {
    const std::string exe = bin + "/scole-" + c;
    if (::access(exe.c_str(), X_OK) != 0)
      throw std::invalid_argument("component executable " + exe + " not found");
  }
  dds::apply_config(o.dds_profile);  // throws naming a missing profile, before anything starts
  DomainLock domain(o.domain);
  const std::string run_id = sc.name + "-" + std::to_string(::getpid()) + "-" +
                             std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                                std::chrono::system_clock::now().time_since_epoch())
                                                .count());

  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  struct sigaction old_int {}, old_term {};
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);

  auto part = dds::make_participant(vendors.at("orchestrator"), static_cast<uint32_t>(domain.domain()));
  auto w_grant = part->make_writer<dds::StepGrantSample>(lockstep::kTopicGrant);
  auto r_status = part->make_reader<dds::StatusSample>(lockstep::kTopicStatus, {true});
  auto r_state = part->make_reader<dds::PlantStateSample>(lockstep::kTopicPlantState);
  auto r_force = part->make_reader<dds::ActuatorForceSample>(lockstep::kTopicActuatorForce);
  std::unique_ptr<dds::Writer<dds::MeasurementSample>> w_bad_meas;
  std::unique_ptr<dds::Writer<dds::CommandSample>> w_bad_cmd;
  std::unique_ptr<dds::Writer<dds::ManeuverCommandSample>> w_bad_man;
  if (o.inject_bad_samples) {
    w_bad_meas = part->make_writer<dds::MeasurementSample>(lockstep::kTopicMeasurement);
    w_bad_cmd = part->make_writer<dds::CommandSample>(lockstep::kTopicCommand);
    w_bad_man = part->make_writer<dds::ManeuverCommandSample>(lockstep::kTopicManeuverCommand);
  }
  RecordComponent recorder(setup, o.out_dir, o.record_dofs);

  std::vector<Child> children;
  for (const char* c : kComponents) {
    lockstep::ProcessOptions po;
    po.component = c;
    po.scenario_path = scenario_path;
    po.run_id = run_id;
    po.domain = static_cast<uint32_t>(domain.domain());
    po.vendor = vendors.at(c);
    po.steps = sc.steps;
    po.dds_profile = o.dds_profile;
    Child ch;
    ch.name = c;
    ch.vendor = po.vendor;
    ch.pid = spawn(bin + "/scole-" + c, lockstep::process_arguments(po));
    ch.running = true;
    children.push_back(ch);
  }

  nlohmann::json failure = nullptr;
  auto fail = [&](const std::string& component, long long step, const std::string& cause) {
    if (failure.is_null()) failure = {{"component", component}, {"step", step}, {"cause", cause}};
  };
  auto reap_all = [&]() {
    for (auto& c : children)
      if (c.running && !reap(c)) {
        fail(c.name, -1,
             WIFSIGNALED(c.status) ? "killed by signal " + std::to_string(WTERMSIG(c.status))
                                   : "exited with status " + std::to_string(WEXITSTATUS(c.status)));
        return true;
      }
    return false;
  };

  std::string controller_name = sc.controller.type;
  // Status: membership, ready, done, failure, rejected counts.
  std::map<std::string, dds::StatusSample> status;
  std::vector<dds::StatusSample> status_buf;
  auto read_status = [&](std::chrono::nanoseconds timeout) {
    status_buf.clear();
    r_status->take(status_buf, timeout);
    for (auto& s : status_buf)
      if (s.run_id == run_id) {
        if (s.component == "controller" && s.state == lockstep::Ready) controller_name = s.text;
        status[s.component] = s;
      }
  };
  auto count_state = [&](int state) {
    int n = 0;
    for (const char* c : kComponents) {
      auto it = status.find(c);
      if (it != status.end() &&
          (state == lockstep::Ready ? it->second.state >= state : it->second.state == state))
        ++n;
    }
    return n;
  };

  // Discovery and the ready handshake: every component ready (its endpoints matched on both
  // sides, the controller holding the design model), then our own endpoints matched.
  const auto startup_deadline = wall0 + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(o.startup_timeout_s));
  while (failure.is_null() && count_state(lockstep::Ready) < kComponentCount) {
    read_status(50ms);
    if (reap_all()) break;
    if (g_signal) fail("orchestrator", -1, "interrupted by signal " + std::to_string(g_signal));
    if (Clock::now() > startup_deadline)
      for (const char* c : kComponents)
        if (!status.count(c) || status[c].state < lockstep::Ready) {
          fail(c, -1, "not ready in " + std::to_string(o.startup_timeout_s) + " s");
          break;
        }
  }
  if (failure.is_null()) {
    const auto left = startup_deadline - Clock::now();
    if (!(w_grant->wait_for_readers(kComponentCount, left) && r_state->wait_for_writers(1, left) &&
          r_force->wait_for_writers(1, left)))
      fail("orchestrator", -1, "own endpoints not matched at startup");
  }

  // The lock-stepped run: grant ahead, record, watch.
  const long long steps = sc.steps;
  const long long last = steps - 1;
  const auto t_run0 = Clock::now();
  dds::StepGrantSample grant;
  grant.run_id = run_id;
  grant.dt_ns = sc.dt_ns;
  grant.step_max = std::min(last, o.grant_window - 1);
  if (failure.is_null()) w_grant->write(grant);

  const int dof = setup.fe.dof();
  const size_t ns = setup.sensors.size(), p = setup.actuators.size();
  long long P = -1, A = -1, recorded = -1;
  std::map<long long, dds::PlantStateSample> states;
  std::map<long long, dds::ActuatorForceSample> forces;
  std::vector<dds::PlantStateSample> sbuf;
  std::vector<dds::ActuatorForceSample> fbuf;
  auto drain = [&](std::chrono::nanoseconds timeout) {
    sbuf.clear();
    fbuf.clear();
    r_state->take(sbuf, timeout);
    r_force->take(fbuf, 0ns);
    for (auto& s : sbuf)
      if (s.run_id == run_id && s.step > recorded && s.step <= steps &&
          check_plant_state(s, dof).empty()) {
        P = std::max<long long>(P, s.step);
        states.emplace(s.step, std::move(s));
      }
    for (auto& f : fbuf)
      if (f.run_id == run_id && f.step >= recorded && f.step <= last &&
          check_actuator_force(f, static_cast<int>(p)).empty()) {
        A = std::max<long long>(A, f.step);
        forces.emplace(f.step, std::move(f));
      }
  };

  ProgressBar bar(o.progress, steps);
  auto last_progress = Clock::now();
  // Record every complete step: PlantState(k) and the ActuatorForce(k-1) that led to it.
  auto record_complete = [&]() {
    for (;;) {
      const long long k = recorded + 1;
      auto st = states.find(k);
      if (st == states.end()) break;
      if (k == 0) {
        recorder.add(0, from_sample(st->second), nullptr);
      } else {
        auto fo = forces.find(k - 1);
        if (fo == forces.end()) break;
        const ActuatorStep a = from_sample(fo->second);
        recorder.add(k, from_sample(st->second), &a);
        forces.erase(fo);
      }
      states.erase(st);
      recorded = k;
      last_progress = Clock::now();
    }
  };
  const auto deadline = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(o.step_deadline_s));
  bool injected = false;
  std::string maneuver_death;  // how the maneuver process ended, while the chain runs on
  Clock::time_point maneuver_dead_at{};
  while (failure.is_null()) {
    // Batching: while the grants are well ahead of the record the run does not wait for
    // us, so take several steps per wake-up (this halves the orchestrator's CPU time, which
    // on two cores is the chain's). Pacing only: no sample or decision depends on it.
    if (o.record_batch_us > 0 && grant.step_max - recorded > o.grant_window / 4)
      ::usleep(static_cast<useconds_t>(o.record_batch_us));
    drain(20ms);
    record_complete();
    bar.show(std::max<long long>(recorded, 0));
    if (grant.step_max < last && recorded + o.grant_window / 2 >= grant.step_max) {
      grant.step_max = std::min(last, recorded + o.grant_window);
      w_grant->write(grant);
    }
    if (o.inject_bad_samples && !injected && recorded >= 5) {
      injected = true;
      const long long f = std::min(last, recorded + 3);
      dds::MeasurementSample m{run_id, f, std::vector<double>(ns, 0.0)};
      dds::CommandSample c{run_id, "intruder", f, std::vector<double>(p, 0.0)};
      dds::ManeuverCommandSample mc{run_id, f, std::vector<double>(p, 0.0)};
      auto bad_m = m;
      auto bad_c = c;
      auto bad_mc = mc;
      w_bad_meas->wait_for_readers(1, 1s);
      w_bad_cmd->wait_for_readers(1, 1s);
      w_bad_man->wait_for_readers(1, 1s);
      bad_m.run_id = bad_c.run_id = bad_mc.run_id = "another-run";  // from another run
      w_bad_meas->write(bad_m);
      w_bad_cmd->write(bad_c);
      w_bad_man->write(bad_mc);
      bad_m = m, bad_c = c, bad_mc = mc;  // NaN
      if (ns) bad_m.values[0] = std::nan("");
      if (p) bad_c.values[0] = bad_mc.values[0] = std::nan("");
      w_bad_meas->write(bad_m);
      w_bad_cmd->write(bad_c);
      w_bad_man->write(bad_mc);
      bad_m = m, bad_c = c, bad_mc = mc;  // wrong length
      bad_m.values.push_back(0.0);
      bad_c.values.push_back(0.0);
      bad_mc.values.push_back(0.0);
      w_bad_meas->write(bad_m);
      w_bad_cmd->write(bad_c);
      w_bad_man->write(bad_mc);
      bad_m = m, bad_c = c, bad_mc = mc;  // a step already done
      bad_m.step = bad_c.step = bad_mc.step = 0;
      w_bad_meas->write(bad_m);
      w_bad_cmd->write(bad_c);
      w_bad_man->write(bad_mc);
    }
    read_status(0ns);
    for (const char* c : kComponents) {
      auto it = status.find(c);
      if (it != status.end() && it->second.state == lockstep::Failed)
        fail(c, it->second.step, it->second.text);
    }
    if (recorded == steps && count_state(lockstep::Done) == kComponentCount) break;
    if (!failure.is_null()) break;
    if (g_signal) {
      fail("orchestrator", recorded + 1, "interrupted by signal " + std::to_string(g_signal));
      break;
    }
    auto waiting = [&](const char* c, long long k) {
      auto it = status.find(c);
      return it != status.end() && it->second.state == lockstep::Waiting && it->second.step == k;
    };
    // The maneuver process runs ahead of the chain (up to the grant): when it dies the chain
    // runs on through the commands it wrote, so record on until the actuators wait for the
    // step it did not deliver (or, bounded, the step deadline passes).
    if (!maneuver_death.empty() &&
        ((recorded == P && A < P && waiting("actuators", P)) ||
         Clock::now() - maneuver_dead_at > deadline)) {
      fail("maneuver", P, maneuver_death);
      break;
    }
    for (auto& c : children) {
      if (c.running && !reap(c)) {
        const std::string cause =
            WIFSIGNALED(c.status) ? "killed by signal " + std::to_string(WTERMSIG(c.status))
                                  : "exited with status " + std::to_string(WEXITSTATUS(c.status));
        if (c.name == "maneuver") {
          maneuver_death = cause;
          maneuver_dead_at = Clock::now();
          continue;
        }
        // The others run on into the step the dead one cannot deliver: take what they (and
        // it, before dying) wrote. One step is in flight at a time: PlantState(P) is out, so
        // sensors, controller and actuators work on step P and the plant on P + 1.
        for (int i = 0; i < 5; ++i) drain(20ms);
        record_complete();  // the failure step is stated against what the record holds
        fail(c.name, c.name == "plant" ? P + 1 : P, cause);
        break;
      }
    }
    if (failure.is_null() && maneuver_death.empty() && Clock::now() - last_progress > deadline) {
      // Stalled: the step in flight is P (P + 1 for the plant once ActuatorForce(P) is in).
      // Sensors, controller and actuators that are done with P report Waiting for P + 1; the
      // first of them in the data flow that does not is the one that stalled. The maneuver
      // process, ahead of the chain, reports Waiting for the first step not yet granted: past
      // P when it has written ManeuverCommand(P).
      // Take whatever is still in flight first, so the decision sees the last statuses.
      for (int i = 0; i < 3; ++i) drain(20ms);
      record_complete();
      read_status(0ns);
      std::string who;
      long long at = P;
      if (recorded == steps) {
        for (const char* c : kComponents)
          if (!status.count(c) || status[c].state < lockstep::Done ||
              status[c].state == lockstep::Waiting) {
            who = c;
            break;
          }
        at = steps;
      } else if (A >= P || waiting("sensors", P)) {
        // The plant is on P + 1, or it stopped while sending PlantState(P): the recorder has
        // it, the sensors still wait for it (a stopped writer cannot repair the delivery).
        who = "plant";
        at = P + 1;
      } else {
        for (const char* c : {"sensors", "controller", "maneuver", "actuators"}) {
          if (std::string(c) == "maneuver") {
            auto it = status.find(c);
            if (it == status.end() || it->second.state != lockstep::Waiting ||
                it->second.step <= P) {
              who = c;
              break;
            }
          } else if (!waiting(c, P + 1)) {
            who = c;
            break;
          }
        }
        if (who.empty()) who = "plant";
      }
      if (who.empty()) who = "orchestrator";
      fail(who, at, "no step recorded in " + std::to_string(o.step_deadline_s) + " s (stalled)");
    }
  }
  bar.done();
  const double lockstep_s = std::chrono::duration<double>(Clock::now() - t_run0).count();

  // End every process: the finish grant, then by PID whatever is still running.
  grant.finish = true;
  try {
    w_grant->write(grant);
  } catch (const std::exception&) {
  }
  const auto end_deadline = Clock::now() + (failure.is_null() ? 3s : 1s);
  for (;;) {
    bool any = false;
    for (auto& c : children) any = reap(c) || any;
    if (!any || Clock::now() > end_deadline) break;
    read_status(10ms);  // a bounded wait on DDS, not a sleep
  }
  for (auto& c : children)
    if (c.running) {
      ::kill(c.pid, SIGKILL);
      reap(c, true);
    }
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);

  long long rejected = 0;
  for (const auto& [name, s] : status) rejected += s.rejected;
  rusage self{};
  ::getrusage(RUSAGE_SELF, &self);
  nlohmann::json extra;
  extra["plant"] = {{"order", sc.plant.order == PlantOrder::Full ? "full" : "quasi_modal"},
                    {"modes", sc.plant.modes}};
  extra["controller"] = controller_name;
  extra["transport"] = o.dds;
  extra["rejected"] = rejected;
  extra["run_id"] = run_id;
  extra["dds_domain"] = domain.domain();
  extra["lockstep_s"] = lockstep_s;
  extra["steps_per_s"] = lockstep_s > 0 && recorded > 0 ? recorded / lockstep_s : 0.0;
  extra["grant_window"] = o.grant_window;
  nlohmann::json procs = nlohmann::json::array();
  procs.push_back({{"component", "orchestrator"}, {"pid", ::getpid()},
                   {"vendor", dds::to_string(vendors.at("orchestrator"))},
                   {"peak_rss_kb", self.ru_maxrss},
                   {"cpu_s", self.ru_utime.tv_sec + self.ru_stime.tv_sec +
                                 1e-6 * (self.ru_utime.tv_usec + self.ru_stime.tv_usec)}});
  for (const auto& c : children)
    procs.push_back({{"component", c.name}, {"pid", c.pid}, {"vendor", dds::to_string(c.vendor)},
                     {"peak_rss_kb", c.peak_rss_kb}, {"cpu_s", c.cpu_s},
                     {"exit", WIFEXITED(c.status) ? WEXITSTATUS(c.status) : -WTERMSIG(c.status)}});
  extra["processes"] = procs;
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  return recorder.finish(failure, wall, extra);
}

}  // namespace scole::distributed
