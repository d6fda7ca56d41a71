#include "distributed.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <deque>
#include <fstream>
#include <optional>
#include <set>
#include <stdexcept>
#include <cmath>
#include <cctype>

#include "record.hpp"
#include "dds/config.hpp"
#include "lockstep/lockstep.hpp"
#include "actuators/actuator_samples.hpp"
#include "plant/plant_samples.hpp"
#include "record.hpp"
#include "roster.hpp"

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

namespace {

std::string shell_quote(const std::string& a) {
  std::string q = "'";
  for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t i = s.find(from); i != std::string::npos; i = s.find(from, i + to.size()))
    s.replace(i, from.size(), to);
  return s;
}

// A member of the run: a component process the orchestrator expects status from.
struct Member {
  std::string name;       // Status key: plant, sensors, maneuver, actuators, or the instance
  std::string component;  // executable: scole-<component>
  bool controller = false;
  ControllerInstance inst;
  bool joined = false;    // started by someone else (no PID here)
  Child child;
  bool gone = false;      // retired or replaced: no longer expected
  int restarts = 0;
  bool restart_pending = false;
  Clock::time_point restart_deadline{};
};

Member controller_member(const ControllerInstance& inst) {
  Member m;
  m.name = inst.name;
  m.component = "controller";
  m.controller = true;
  m.inst = inst;
  return m;
}

}  // namespace

std::string registry_dir() {
  const char* env = std::getenv("SCOLE_RUN_REGISTRY");
  return env && *env ? env : "/tmp/scole-runs";
}

nlohmann::json run_distributed(const Options& o) {
  const auto wall0 = Clock::now();
  const auto vendors = vendors_for(o.dds);
  if (o.grant_window < 1) throw std::invalid_argument("grant window: expected >= 1");
  const std::string scenario_path = std::filesystem::absolute(o.scenario_path).string();
  const Scenario sc = load_for_run(scenario_path, o.steps);
  const RunSetup setup = make_setup(sc);
  Roster roster(sc);
  const std::string bin = o.bin_dir.empty() ? self_dir() : o.bin_dir;
  for (const char* c : kComponents) {
    const std::string exe = bin + "/scole-" + c;
    if (::access(exe.c_str(), X_OK) != 0)
      throw std::invalid_argument("component executable " + exe + " not found");
  }
  // Every controller that starts with the run must be buildable from the design model.
  for (const auto& inst : startup_instances(sc)) make_instance_law(setup.design, sc, inst);
  if (!o.run_id.empty())
    for (char ch : o.run_id)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.'))
        throw std::invalid_argument("--run-id " + o.run_id + ": only letters, digits, '-', '_', '.'");
  dds::apply_config(o.dds_profile);  // throws naming a missing profile, before anything starts
  DomainLock domain(o.domain);
  const std::string run_id =
      !o.run_id.empty() ? o.run_id
                        : sc.name + "-" + std::to_string(::getpid()) + "-" +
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
  auto w_grant = part->make_writer<dds::StepGrantSample>(lockstep::kTopicGrant, {true});
  auto r_status = part->make_reader<dds::StatusSample>(lockstep::kTopicStatus, {true});
  auto r_state = part->make_reader<dds::PlantStateSample>(lockstep::kTopicPlantState);
  auto r_force = part->make_reader<dds::ActuatorForceSample>(lockstep::kTopicActuatorForce);
  auto r_shadow = part->make_reader<dds::CommandSample>(lockstep::kTopicShadowCommand);
  auto r_swap = part->make_reader<dds::SwapRequestSample>(lockstep::kTopicSwapRequest);
  auto w_reply = part->make_writer<dds::SwapReplySample>(lockstep::kTopicSwapReply, {true});
  std::unique_ptr<dds::Writer<dds::MeasurementSample>> w_bad_meas;
  std::unique_ptr<dds::Writer<dds::CommandSample>> w_bad_cmd;
  std::unique_ptr<dds::Writer<dds::ManeuverCommandSample>> w_bad_man;
  if (o.inject_bad_samples) {
    w_bad_meas = part->make_writer<dds::MeasurementSample>(lockstep::kTopicMeasurement, {true});
    w_bad_cmd = part->make_writer<dds::CommandSample>(lockstep::kTopicCommand, {true});
    w_bad_man = part->make_writer<dds::ManeuverCommandSample>(lockstep::kTopicManeuverCommand);
  }
  RecordComponent recorder(setup, o.out_dir, o.record_dofs);

  // The members: plant, sensors, maneuver, actuators and the controllers the run starts with.
  std::vector<Member> members;
  for (const char* c : {"plant", "sensors", "maneuver", "actuators"}) {
    Member m;
    m.name = m.component = c;
    members.push_back(m);
  }
  for (const auto& inst : startup_instances(sc)) members.push_back(controller_member(inst));
  auto launch_of = [&](const Member& m) -> const LaunchEntry* {
    for (const auto& l : sc.launch)
      for (const auto& c : l.components)
        if (c == m.name || (m.controller && (c == "controllers" ||
                                             c == sc.controllers[static_cast<size_t>(m.inst.def)].name)))
          return &l;
    return nullptr;
  };
  auto start = [&](Member& m) {
    lockstep::ProcessOptions po;
    po.component = m.component;
    po.name = m.name;
    po.scenario_path = scenario_path;
    po.run_id = run_id;
    po.domain = static_cast<uint32_t>(domain.domain());
    po.vendor = vendors.at(m.controller ? "controller" : m.component);
    po.steps = sc.steps;
    po.dds_profile = o.dds_profile;
    m.child = Child{};
    m.child.name = m.name;
    m.child.vendor = po.vendor;
    const std::string exe = bin + "/scole-" + m.component;
    const LaunchEntry* l = launch_of(m);
    if (l && l->join) {
      m.joined = true;
      return;
    }
    const auto args = lockstep::process_arguments(po);
    if (l) {
      std::string a;
      for (const auto& x : args) a += (a.empty() ? "" : " ") + shell_quote(x);
      std::string cmd = replace_all(l->command, "{exe}", shell_quote(exe));
      cmd = replace_all(cmd, "{args}", a);
      cmd = replace_all(cmd, "{component}", m.name);
      cmd = replace_all(cmd, "{run_id}", run_id);
      cmd = replace_all(cmd, "{domain}", std::to_string(domain.domain()));
      m.child.pid = spawn("/bin/sh", {"-c", "exec " + cmd});
    } else {
      m.child.pid = spawn(exe, args);
    }
    m.child.running = true;
  };
  std::vector<Child> finished_children;  // processes replaced or retired, for the summary
  for (auto& m : members) start(m);

  nlohmann::json failure = nullptr;
  auto fail = [&](const std::string& component, long long step, const std::string& cause) {
    if (failure.is_null()) failure = {{"component", component}, {"step", step}, {"cause", cause}};
  };
  auto exit_cause = [](const Child& c) {
    return WIFSIGNALED(c.status) ? "killed by signal " + std::to_string(WTERMSIG(c.status))
                                 : "exited with status " + std::to_string(WEXITSTATUS(c.status));
  };

  std::map<std::string, std::string> law_names;  // instance -> its law (Ready text)
  std::map<std::string, dds::StatusSample> status;
  std::vector<dds::StatusSample> status_buf;
  auto read_status = [&](std::chrono::nanoseconds timeout) {
    status_buf.clear();
    r_status->take(status_buf, timeout);
    for (auto& s : status_buf)
      if (s.run_id == run_id) {
        if (s.state == lockstep::Ready) law_names[s.component] = s.text;
        status[s.component] = s;
      }
  };
  auto member_ready = [&](const Member& m) {
    auto it = status.find(m.name);
    if (it == status.end() || it->second.state < lockstep::Ready) return false;
    return m.joined || it->second.pid == m.child.pid;  // the process we started, not its predecessor
  };
  auto all_ready = [&]() {
    for (const auto& m : members)
      if (!m.gone && !member_ready(m)) return false;
    return true;
  };

  // Discovery and the ready handshake.
  const auto startup_deadline = wall0 + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(o.startup_timeout_s));
  auto reap_startup = [&]() {
    for (auto& m : members)
      if (!m.joined && m.child.running && !reap(m.child)) {
        fail(m.name, -1, exit_cause(m.child));
        return true;
      }
    return false;
  };
  while (failure.is_null() && !all_ready()) {
    read_status(50ms);
    if (reap_startup()) break;
    if (g_signal) fail("orchestrator", -1, "interrupted by signal " + std::to_string(g_signal));
    if (Clock::now() > startup_deadline)
      for (const auto& m : members)
        if (!member_ready(m)) {
          fail(m.name, -1,
               std::string(m.joined ? "did not join" : "not ready") + " in " +
                   std::to_string(o.startup_timeout_s) + " s");
          break;
        }
  }
  const size_t n_controllers_start = members.size() - 4;
  if (failure.is_null()) {
    const auto left = startup_deadline - Clock::now();
    if (!(w_grant->wait_for_readers(members.size(), left) && r_state->wait_for_writers(1, left) &&
          r_force->wait_for_writers(1, left) && r_shadow->wait_for_writers(n_controllers_start, left)))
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
  auto set_swaps = [&]() {
    grant.swap_step.clear();
    grant.swap_from.clear();
    grant.swap_to.clear();
    for (const auto& e : roster.swaps()) {
      grant.swap_step.push_back(e.step);
      grant.swap_from.push_back(e.from);
      grant.swap_to.push_back(e.to);
    }
  };
  set_swaps();
  if (failure.is_null()) w_grant->write(grant);
  // Where the run can be found by `scole swap` once it goes on (removed at the end).
  const std::string reg_path = registry_dir() + "/" + run_id + ".json";
  {
    std::error_code ec;
    std::filesystem::create_directories(registry_dir(), ec);
    // Written whole, then renamed: a reader never sees half a file.
    const std::string tmp = reg_path + ".tmp";
    std::ofstream reg(tmp);
    reg << nlohmann::json{{"run_id", run_id},
                          {"domain", domain.domain()},
                          {"dds", std::string(dds::to_string(vendors.at("orchestrator")))},
                          {"dds_profile", o.dds_profile},
                          {"pid", ::getpid()},
                          {"scenario", scenario_path}}
               .dump()
        << "\n";
    reg.close();
    std::filesystem::rename(tmp, reg_path, ec);
  }
  if (o.announce)
    std::fprintf(stderr, "run %s on DDS domain %d (swap: scole swap --run %s --to CONTROLLER)\n",
                 run_id.c_str(), domain.domain(), run_id.c_str());


  const int dof = setup.fe.dof();
  const size_t ns = setup.sensors.size(), p = setup.actuators.size();
  long long P = -1, A = -1, recorded = -1;
  std::map<long long, dds::PlantStateSample> states;
  std::map<long long, dds::ActuatorForceSample> forces;
  std::vector<dds::PlantStateSample> sbuf;
  std::vector<dds::ActuatorForceSample> fbuf;
  std::vector<dds::CommandSample> shbuf;
  // Shadow commands, written beside the applied feedback of the same step once it is known.
  std::map<long long, std::vector<dds::CommandSample>> shadow;
  std::unique_ptr<std::ofstream> shadow_csv;
  auto g17 = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };
  long long shadow_rows = 0;
  std::map<std::string, ControllerInstance> instance_by_name;
  for (auto& inst : all_instances(sc)) instance_by_name.emplace(inst.name, inst);
  auto write_shadow = [&](long long upto, const ActuatorStep* applied) {
    while (!shadow.empty() && shadow.begin()->first <= upto) {
      for (const auto& c : shadow.begin()->second) {
        auto found = instance_by_name.find(c.controller);
        if (found == instance_by_name.end()) continue;  // not a controller of this scenario
        const ControllerInstance& inst = found->second;
        if (c.values.size() != inst.actuators.size() || o.out_dir.empty()) continue;
        if (!shadow_csv) {
          make_dirs(o.out_dir);
          shadow_csv = std::make_unique<std::ofstream>(o.out_dir + "/shadow.csv");
          *shadow_csv << "step,t_s,controller,actuator,shadow_command_lbf_or_ftlb,"
                         "applied_feedback_lbf_or_ftlb\n";
        }
        for (size_t i = 0; i < inst.actuators.size(); ++i) {
          const int a = inst.actuators[i];
          const double fb_applied = applied && applied->step == c.step ? applied->feedback(a)
                                                                        : std::nan("");
          *shadow_csv << c.step << ',' << g17(static_cast<double>(c.step) * sc.dt_s()) << ','
                      << c.controller << ',' << sc.actuators[static_cast<size_t>(a)].name << ','
                      << g17(c.values[i]) << ',' << (std::isnan(fb_applied) ? "" : g17(fb_applied))
                      << '\n';
          ++shadow_rows;
        }
      }
      shadow.erase(shadow.begin());
    }
    if (shadow_csv) shadow_csv->flush();
  };
  auto drain = [&](std::chrono::nanoseconds timeout) {
    sbuf.clear();
    fbuf.clear();
    shbuf.clear();
    r_state->take(sbuf, timeout);
    r_force->take(fbuf, 0ns);
    r_shadow->take(shbuf, 0ns);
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
    for (auto& c : shbuf)
      if (c.run_id == run_id && c.step >= recorded && c.step <= last && lockstep::all_finite(c.values))
        shadow[c.step].push_back(std::move(c));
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
        write_shadow(k - 1, &a);
        forces.erase(fo);
      }
      states.erase(st);
      recorded = k;
      last_progress = Clock::now();
    }
  };

  // Swaps asked for while the run goes on (scole swap), one at a time.
  struct LiveSwap {
    dds::SwapRequestSample req;
    SwapEntry e;
    std::vector<size_t> launched;  // members started for it
    Clock::time_point deadline{};
    bool scheduled = false;
  };
  std::deque<dds::SwapRequestSample> requests;
  std::optional<LiveSwap> live;
  std::vector<dds::SwapRequestSample> rqbuf;
  std::vector<std::pair<long long, dds::SwapReplySample>> awaiting_done;  // takeover step, reply
  // A reply that cannot be written (the requester gone) must not stop the run.
  auto send_reply = [&](const dds::SwapReplySample& s) {
    try {
      w_reply->write(s);
    } catch (const std::exception&) {
    }
  };
  auto reply = [&](const dds::SwapRequestSample& r, int state, long long step, const std::string& from,
                   const std::string& to, const std::string& reason) {
    dds::SwapReplySample s{run_id, r.request_id, state, step, from, to, reason};
    send_reply(s);
    return s;
  };
  auto member_index = [&](const std::string& name) -> int {
    for (size_t i = 0; i < members.size(); ++i)
      if (members[i].name == name && !members[i].gone) return static_cast<int>(i);
    return -1;
  };
  nlohmann::json refused = nlohmann::json::array();
  auto refuse = [&](const dds::SwapRequestSample& r, const std::string& from, const std::string& why) {
    reply(r, 0, -1, from, r.to, why);
    refused.push_back({{"to", r.to}, {"at_step", r.at_step}, {"reason", why}});
  };
  auto end_member = [&](Member& m) {
    if (!m.joined && m.child.running) {
      ::kill(m.child.pid, SIGKILL);
      reap(m.child, true);
    }
    if (!m.joined) finished_children.push_back(m.child);
    m.gone = true;
  };
  // Starts handling a request: checks what can be checked now, starts missing processes.
  auto begin_swap = [&](const dds::SwapRequestSample& r) {
    LiveSwap ls;
    ls.req = r;
    ls.e.to = r.to;
    ls.e.how = "live";
    if (r.at_step >= 0 && r.at_step <= grant.step_max) {
      refuse(r, "", "step " + std::to_string(r.at_step) + " is already past (steps up to " +
                        std::to_string(grant.step_max) + " are granted)");
      return;
    }
    ls.e.step = std::max<long long>(r.at_step, grant.step_max + 1);
    std::string why = roster.check(ls.e);
    const int def = controller_index(sc, r.to);
    if (why.empty()) {
      try {
        for (const auto& inst : instances_of(sc, def)) make_instance_law(setup.design, sc, inst);
      } catch (const std::invalid_argument& e) {
        why = e.what();
      }
    }
    if (why.empty()) {
      // Processes of a controller swapped out earlier end at its retirement step: they cannot
      // come back; new ones start once they have gone.
      const auto ever = roster.ever_active();
      if (std::find(ever.begin(), ever.end(), def) != ever.end())
        for (const auto& inst : instances_of(sc, def))
          if (member_index(inst.name) >= 0)
            why = "'" + r.to + "' is still retiring (its processes end at its swap step); ask "
                  "again once they have";
    }
    if (!why.empty()) {
      refuse(r, ls.e.from, why);
      return;
    }
    for (const auto& inst : instances_of(sc, def)) {
      if (member_index(inst.name) >= 0) continue;
      members.push_back(controller_member(inst));
      start(members.back());
      ls.launched.push_back(members.size() - 1);
    }
    ls.deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(o.swap_startup_timeout_s));
    live = ls;
  };
  // Schedules the swap once every process of the new controller is ready.
  auto advance_swap = [&]() {
    if (!live) return;
    LiveSwap& ls = *live;
    const int def = controller_index(sc, ls.e.to);
    bool up = true;
    for (const auto& inst : instances_of(sc, def)) {
      const int i = member_index(inst.name);
      if (i < 0 || !member_ready(members[static_cast<size_t>(i)])) up = false;
    }
    if (!up) {
      std::string dead;
      for (size_t i : ls.launched)
        if (!members[i].joined && !members[i].child.running) dead = members[i].name;
      if (dead.empty() && Clock::now() < ls.deadline) return;
      for (size_t i : ls.launched) end_member(members[i]);
      refuse(ls.req, ls.e.from,
             dead.empty() ? "'" + ls.e.to + "' did not come up in " +
                                std::to_string(o.swap_startup_timeout_s) + " s"
                          : "'" + dead + "' exited while starting");
      live.reset();
      return;
    }
    // Every process is up and in shadow: the first step not granted yet (or the one asked).
    ls.e.step = std::max<long long>(ls.req.at_step, grant.step_max + 1);
    ls.e.from.clear();
    const std::string why = roster.check(ls.e);
    if (!why.empty()) {
      for (size_t i : ls.launched) end_member(members[i]);
      refuse(ls.req, ls.e.from, why);
      live.reset();
      return;
    }
    roster.add(ls.e);
    set_swaps();
    w_grant->write(grant);  // everyone knows before step e.step is granted
    awaiting_done.emplace_back(ls.e.step, reply(ls.req, 1, ls.e.step, ls.e.from, ls.e.to, ""));
    live.reset();
  };

  // Controller faults.
  nlohmann::json restarts = nlohmann::json::array();
  struct Fallback {
    std::string from;
    Clock::time_point since;
  };
  std::optional<Fallback> fallback;
  auto holding = [&]() {
    if (fallback) return true;
    for (const auto& m : members)
      if (!m.gone && m.restart_pending) return true;
    return false;
  };
  // A controller process ended: retired as planned, or a fault handled by the policy.
  auto controller_ended = [&](Member& m) {
    const int def = m.inst.def;
    read_status(0ns);
    auto st = status.find(m.name);
    const bool said_done = st != status.end() && st->second.state == lockstep::Done &&
                           st->second.pid == m.child.pid;
    const bool clean = WIFEXITED(m.child.status) && WEXITSTATUS(m.child.status) == 0;
    const long long k0 = std::max<long long>(recorded, 0);
    const bool active_now = roster.active_from(def, k0);
    const bool retires = roster.retires_after(def, k0);
    if ((clean && (said_done || retires)) || !active_now) {
      // Retired after a swap, or finished; or a shadow or standby ended (nothing depends on it).
      finished_children.push_back(m.child);
      m.gone = true;
      return;
    }
    const std::string cause = exit_cause(m.child);
    if (sc.faults.controller == ControllerFaultPolicy::Restart && !m.joined &&
        m.restarts < sc.faults.max_restarts) {
      finished_children.push_back(m.child);
      ++m.restarts;
      restarts.push_back({{"component", m.name}, {"step", P}, {"cause", cause}});
      start(m);
      m.restart_pending = true;
      m.restart_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(sc.faults.restart_timeout_s));
      return;
    }
    if (sc.faults.controller == ControllerFaultPolicy::Fallback && !fallback &&
        sc.controllers[static_cast<size_t>(def)].name != sc.faults.fallback) {
      const int fb = controller_index(sc, sc.faults.fallback);
      if (sc.controllers[static_cast<size_t>(fb)].actuators ==
          sc.controllers[static_cast<size_t>(def)].actuators) {
        finished_children.push_back(m.child);
        m.gone = true;
        fallback = Fallback{sc.controllers[static_cast<size_t>(def)].name, Clock::now()};
        restarts.push_back({{"component", m.name}, {"step", P}, {"cause", cause},
                            {"fallback", sc.faults.fallback}});
        return;
      }
    }
    fail(m.name, P, cause);
  };

  const auto deadline = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(o.step_deadline_s));
  bool injected = false;
  std::string maneuver_death;  // how the maneuver process ended, while the chain runs on
  Clock::time_point maneuver_dead_at{};
  auto waiting = [&](const std::string& c, long long k) {
    auto it = status.find(c);
    return it != status.end() && it->second.state == lockstep::Waiting && it->second.step == k;
  };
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
    // Swap requests and replies.
    rqbuf.clear();
    r_swap->take(rqbuf, 0ns);
    for (auto& r : rqbuf)
      if (r.run_id == run_id) requests.push_back(r);
    if (!live && !requests.empty() && !fallback) {
      auto r = requests.front();
      requests.pop_front();
      begin_swap(r);
    }
    advance_swap();
    for (auto it = awaiting_done.begin(); it != awaiting_done.end();)
      if (recorded > it->first) {  // ActuatorForce(step) is recorded: the new command applied
        it->second.state = 2;
        send_reply(it->second);
        it = awaiting_done.erase(it);
      } else {
        ++it;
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
    for (const auto& m : members) {
      if (m.gone) continue;
      auto it = status.find(m.name);
      if (it != status.end() && it->second.state == lockstep::Failed &&
          (m.joined || it->second.pid == m.child.pid))
        fail(m.name, it->second.step, it->second.text);
    }
    // Restarted controllers back, or not in time.
    for (auto& m : members)
      if (!m.gone && m.restart_pending) {
        if (member_ready(m)) {
          m.restart_pending = false;
          last_progress = Clock::now();
        } else if (Clock::now() > m.restart_deadline) {
          fail(m.name, P, "restarted, but not ready in " +
                              std::to_string(sc.faults.restart_timeout_s) + " s");
        }
      }
    // Fallback: once the chain is held at the step the dead controller did not command (the
    // actuators wait for it, their force of the step before is recorded), the standby takes
    // over from exactly that step.
    if (fallback && failure.is_null()) {
      const long long Q = A + 1;
      if (recorded == Q && waiting("actuators", Q) && Clock::now() - fallback->since > 300ms) {
        SwapEntry e{Q, fallback->from, sc.faults.fallback, "fallback"};
        const std::string why = roster.check(e);
        if (!why.empty()) {
          fail(fallback->from, Q, "fallback to '" + sc.faults.fallback + "' impossible: " + why);
        } else {
          roster.add(e);
          set_swaps();
          w_grant->write(grant);
          last_progress = Clock::now();
        }
        fallback.reset();
      } else if (Clock::now() - fallback->since > std::chrono::seconds(30)) {
        fail(fallback->from, P, "fallback: the chain did not come to rest at a step boundary");
      }
    }
    // Done: every step recorded and every member that the last step needs says so (a
    // standby or shadow controller is ended with the run, whatever it is doing).
    auto needed = [&](const Member& m) {
      return !m.gone && !(m.controller && !roster.active(m.inst.def, last));
    };
    bool done = recorded == steps;
    if (done)
      for (const auto& m : members)
        if (needed(m) && (!status.count(m.name) || status[m.name].state != lockstep::Done)) done = false;
    if (done) break;
    if (!failure.is_null()) break;
    if (g_signal) {
      fail("orchestrator", recorded + 1, "interrupted by signal " + std::to_string(g_signal));
      break;
    }
    // The maneuver process runs ahead of the chain (up to the grant): when it dies the chain
    // runs on through the commands it wrote, so record on until the actuators wait for the
    // step it did not deliver (or, bounded, the step deadline passes).
    if (!maneuver_death.empty() &&
        ((recorded == P && A < P && waiting("actuators", P)) ||
         Clock::now() - maneuver_dead_at > deadline)) {
      fail("maneuver", P, maneuver_death);
      break;
    }
    for (auto& m : members) {
      if (m.gone || m.joined || !m.child.running || reap(m.child)) continue;
      if (m.name == "maneuver") {
        maneuver_death = exit_cause(m.child);
        maneuver_dead_at = Clock::now();
        continue;
      }
      if (m.controller && (sc.faults.controller != ControllerFaultPolicy::Abort ||
                           WIFEXITED(m.child.status))) {
        controller_ended(m);
        if (!failure.is_null()) break;
        continue;
      }
      // The others run on into the step the dead one cannot deliver: take what they (and
      // it, before dying) wrote. One step is in flight at a time: PlantState(P) is out, so
      // sensors, controllers and actuators work on step P and the plant on P + 1.
      for (int i = 0; i < 5; ++i) drain(20ms);
      record_complete();  // the failure step is stated against what the record holds
      fail(m.name, m.name == "plant" ? P + 1 : P, exit_cause(m.child));
      break;
    }
    if (failure.is_null() && maneuver_death.empty() && !holding() &&
        Clock::now() - last_progress > deadline) {
      // Stalled: the step in flight is P (P + 1 for the plant once ActuatorForce(P) is in).
      // Sensors, controllers and actuators that are done with P report Waiting for P + 1; the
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
        for (const auto& m : members)
          if (needed(m) && (!status.count(m.name) || status[m.name].state < lockstep::Done ||
                            status[m.name].state == lockstep::Waiting)) {
            who = m.name;
            break;
          }
        at = steps;
      } else if (A >= P || waiting("sensors", P)) {
        // The plant is on P + 1, or it stopped while sending PlantState(P): the recorder has
        // it, the sensors still wait for it (a stopped writer cannot repair the delivery).
        who = "plant";
        at = P + 1;
      } else {
        std::vector<std::string> chain{"sensors"};
        for (const auto& m : members)
          if (!m.gone && m.controller && roster.active(m.inst.def, P)) chain.push_back(m.name);
        chain.push_back("maneuver");
        chain.push_back("actuators");
        for (const auto& c : chain) {
          if (c == "maneuver") {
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
  write_shadow(steps, nullptr);
  // Requests still open when the run ends.
  if (live) refuse(live->req, live->e.from, "the run ended");
  for (const auto& r : requests) refuse(r, "", "the run ended");
  for (auto& [k, rep] : awaiting_done) {
    rep.state = 0;
    rep.reason = "the run ended before step " + std::to_string(k);
    send_reply(rep);
  }

  // End every process: the finish grant, then by PID whatever is still running.
  grant.finish = true;
  try {
    w_grant->write(grant);
  } catch (const std::exception&) {
  }
  const auto end_deadline = Clock::now() + (failure.is_null() ? 3s : 1s);
  for (;;) {
    bool any = false;
    for (auto& m : members)
      if (!m.joined) any = reap(m.child) || any;
    if (!any || Clock::now() > end_deadline) break;
    read_status(10ms);  // a bounded wait on DDS, not a sleep
  }
  for (auto& m : members)
    if (!m.joined && m.child.running) {
      ::kill(m.child.pid, SIGKILL);
      reap(m.child, true);
    }
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  std::error_code ec;
  std::filesystem::remove(reg_path, ec);

  long long rejected = 0;
  for (const auto& [name, s] : status) rejected += s.rejected;
  rusage self{};
  ::getrusage(RUSAGE_SELF, &self);
  nlohmann::json extra;
  extra["plant"] = {{"order", sc.plant.order == PlantOrder::Full ? "full" : "quasi_modal"},
                    {"modes", sc.plant.modes}};
  std::string controller_name;
  for (const auto& m : members)
    if (m.controller && sc.controllers[static_cast<size_t>(m.inst.def)].active &&
        law_names.count(m.name)) {
      const std::string n = law_names[m.name] + (m.inst.per_node ? " per node" : "");
      if (controller_name.find(n) == std::string::npos)
        controller_name += (controller_name.empty() ? "" : "; ") + n;
    }
  extra["controller"] = controller_name;
  extra["transport"] = o.dds;
  extra["rejected"] = rejected;
  extra["run_id"] = run_id;
  extra["dds_domain"] = domain.domain();
  extra["lockstep_s"] = lockstep_s;
  extra["steps_per_s"] = lockstep_s > 0 && recorded > 0 ? recorded / lockstep_s : 0.0;
  extra["grant_window"] = o.grant_window;
  extra["swaps"] = swaps_json(roster.swaps());
  extra["swaps_refused"] = refused;
  extra["controller_faults"] = restarts;
  extra["shadow_rows"] = shadow_rows;
  nlohmann::json procs = nlohmann::json::array();
  procs.push_back({{"component", "orchestrator"}, {"pid", ::getpid()},
                   {"vendor", dds::to_string(vendors.at("orchestrator"))},
                   {"peak_rss_kb", self.ru_maxrss},
                   {"cpu_s", self.ru_utime.tv_sec + self.ru_stime.tv_sec +
                                 1e-6 * (self.ru_utime.tv_usec + self.ru_stime.tv_usec)}});
  std::vector<Child> all = finished_children;
  for (const auto& m : members)
    if (!m.gone && !m.joined) all.push_back(m.child);
  for (const auto& c : all)
    procs.push_back({{"component", c.name}, {"pid", c.pid}, {"vendor", dds::to_string(c.vendor)},
                     {"peak_rss_kb", c.peak_rss_kb}, {"cpu_s", c.cpu_s},
                     {"exit", WIFEXITED(c.status) ? WEXITSTATUS(c.status) : -WTERMSIG(c.status)}});
  extra["processes"] = procs;
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  return recorder.finish(failure, wall, extra);
}

nlohmann::json request_swap(const SwapRequestOptions& o) {
  namespace fs = std::filesystem;
  std::string run_id = o.run_id;
  nlohmann::json reg;
  auto read_reg = [&](const fs::path& f) {
    std::ifstream in(f);
    try {
      return nlohmann::json::parse(in);
    } catch (const std::exception&) {
      return nlohmann::json();
    }
  };
  std::vector<nlohmann::json> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(registry_dir(), ec)) {
    if (e.path().extension() != ".json") continue;
    nlohmann::json j = read_reg(e.path());
    if (j.is_object() && j.contains("run_id") && j.contains("pid") &&
        ::kill(j["pid"].get<int>(), 0) == 0)
      found.push_back(j);
  }
  if (run_id.empty()) {
    if (found.size() != 1 || o.domain >= 0) {
      std::string ids;
      for (const auto& j : found) ids += " " + j["run_id"].get<std::string>();
      throw std::invalid_argument(found.empty() ? "no run is going on here (give --run and --domain for a run on another host)"
                                                : "several runs are going on; name one with --run:" + ids);
    }
    reg = found[0];
    run_id = reg["run_id"];
  } else {
    for (const auto& j : found)
      if (j["run_id"] == run_id) reg = j;
    if (reg.is_null() && o.domain < 0)
      throw std::invalid_argument("run '" + run_id + "' is not going on here (" + registry_dir() +
                                  "); for a run on another host give --domain");
  }
  const int domain = o.domain >= 0 ? o.domain : reg["domain"].get<int>();
  const std::string profile = !o.dds_profile.empty() ? o.dds_profile
                              : reg.contains("dds_profile") ? reg["dds_profile"].get<std::string>()
                                                            : "loopback";
  if (o.to.empty()) throw std::invalid_argument("--to: the controller to swap in is required");
  dds::apply_config(profile);
  auto part = dds::make_participant(dds::vendor_from_string(o.dds), static_cast<uint32_t>(domain));
  auto r_reply = part->make_reader<dds::SwapReplySample>(lockstep::kTopicSwapReply, {true});
  auto w_req = part->make_writer<dds::SwapRequestSample>(lockstep::kTopicSwapRequest);
  const auto t0 = Clock::now();
  const auto limit = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout_s));
  nlohmann::json out{{"run_id", run_id}, {"to", o.to}, {"state", "no reply"}, {"step", -1},
                     {"from", ""}, {"reason", ""}};
  if (!w_req->wait_for_readers(1, limit) || !r_reply->wait_for_writers(1, limit)) {
    out["reason"] = "the orchestrator of run '" + run_id + "' did not answer on DDS domain " +
                    std::to_string(domain);
    return out;
  }
  dds::SwapRequestSample req{run_id,
                             std::to_string(::getpid()) + "-" +
                                 std::to_string(std::chrono::duration_cast<std::chrono::microseconds>(
                                                    std::chrono::system_clock::now().time_since_epoch())
                                                    .count()),
                             o.to, o.at_step};
  const auto t_req = Clock::now();
  w_req->write(req);
  std::vector<dds::SwapReplySample> buf;
  const std::string reg_file = registry_dir() + "/" + run_id + ".json";
  const bool local = fs::exists(reg_file, ec);
  out["reason"] = "no answer from the orchestrator in " + std::to_string(o.timeout_s) + " s";
  while (Clock::now() - t0 < limit) {
    // The run has ended (its registry entry is gone): take what it answered, then stop.
    const bool ended = local && !fs::exists(reg_file, ec);
    buf.clear();
    r_reply->take(buf, ended ? 200ms : 100ms);
    for (const auto& r : buf) {
      if (r.run_id != run_id || r.request_id != req.request_id) continue;
      const double after = std::chrono::duration<double>(Clock::now() - t_req).count();
      out["step"] = r.step;
      out["from"] = r.from;
      out["reason"] = r.reason;
      if (r.state == 0) {
        out["state"] = "refused";
        return out;
      }
      if (r.state == 1) {
        out["state"] = "scheduled";
        out["scheduled_after_s"] = after;
        if (!o.wait_done) return out;
      }
      if (r.state == 2) {
        out["state"] = "done";
        out["done_after_s"] = after;
        return out;
      }
    }
    if (ended) {
      out["reason"] = "the run ended before the swap was done";
      return out;
    }
  }
  return out;
}

}  // namespace scole::distributed
