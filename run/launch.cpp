#include "run/launch.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>

#include "common/lockstep/lockstep.hpp"
#include "nodes/components.hpp"

namespace scole::distributed {

namespace {

using Clock = std::chrono::steady_clock;

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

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

// Waits until `pid` has exited (not reaped) or `until` passes; false if it cannot tell.
bool exited_by(pid_t pid, Clock::time_point until) {
  const int fd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
  if (fd < 0) return false;
  pollfd p{fd, POLLIN, 0};
  int r = 0;
  do {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
    r = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, left.count())));
  } while (r < 0 && errno == EINTR);
  ::close(fd);
  return r > 0;
}

}  // namespace

std::string exit_cause(const Child& c) {
  return WIFSIGNALED(c.status) ? "killed by signal " + std::to_string(WTERMSIG(c.status))
                               : "exited with status " + std::to_string(WEXITSTATUS(c.status));
}

SignalGuard::SignalGuard() {
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  ::sigaction(SIGINT, &sa, &old_int_);
  ::sigaction(SIGTERM, &sa, &old_term_);
}

SignalGuard::~SignalGuard() { restore(); }

void SignalGuard::restore() {
  if (!installed_) return;
  installed_ = false;
  ::sigaction(SIGINT, &old_int_, nullptr);
  ::sigaction(SIGTERM, &old_term_, nullptr);
}

int SignalGuard::received() { return g_signal; }

Processes::~Processes() {
  for (pid_t pid : running_) {
    ::kill(-pid, SIGTERM);
    ::kill(pid, SIGTERM);
  }
  const auto until = Clock::now() + std::chrono::seconds(1);
  for (pid_t pid : running_) {
    if (!exited_by(pid, until)) {
      ::kill(-pid, SIGKILL);
      ::kill(pid, SIGKILL);
    }
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
  }
}

namespace {
// A pipe whose read end holds `text` alone (the write end closed), or -1 without `text`. The
// text is at most a few hundred bytes: it fits the pipe's buffer, so nothing waits for a reader.
int input_pipe(const std::string* text) {
  if (text == nullptr) return -1;
  int fd[2];
  if (::pipe2(fd, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const ssize_t n = ::write(fd[1], text->data(), text->size());
  ::close(fd[1]);
  if (n != static_cast<ssize_t>(text->size())) {
    ::close(fd[0]);
    throw std::runtime_error("cannot write a member's stdin");
  }
  return fd[0];
}
}  // namespace

pid_t Processes::spawn(const std::string& exe, const std::vector<std::string>& args,
                       const cpu_set_t* cpus, const std::string* input) {
  const int in = input_pipe(input);
  std::vector<std::string> storage{exe};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    if (in >= 0) ::close(in);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    if (in >= 0 && ::dup2(in, 0) != 0) ::_exit(126);
    // Only async-signal-safe calls until exec. The child dies with the orchestrator.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(126);
    // A process group of its own: what a [[launch]] wrapper forks on this host is ended with it.
    ::setpgid(0, 0);
    ::signal(SIGINT, SIG_IGN);  // a terminal's ^C reaches the orchestrator, which ends us
    // Nothing of the orchestrator's but stdin, stdout and stderr: its DDS sockets (not
    // close-on-exec) would stay bound in every member, and its record files stay open there.
    ::close_range(3, ~0U, 0);
    if (cpus != nullptr && ::sched_setaffinity(0, sizeof *cpus, cpus) != 0) ::_exit(125);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // either side may come first; the other then fails harmlessly
  if (in >= 0) ::close(in);
  running_.insert(pid);
  return pid;
}

bool Processes::reap(Child& c, bool block) {
  if (!c.running) return false;
  rusage ru{};
  int st = 0;
  const pid_t r = ::wait4(c.pid, &st, block ? 0 : WNOHANG, &ru);
  if (r == c.pid) {
    running_.erase(c.pid);
    c.running = false;
    c.status = st;
    c.peak_rss_kb = ru.ru_maxrss;
    c.cpu_s = ru.ru_utime.tv_sec + ru.ru_stime.tv_sec +
              1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  }
  return c.running;
}

void Processes::signal_kill(const Child& c) {
  if (!c.running) return;
  ::kill(-c.pid, SIGKILL);  // its group: the processes a wrapper forked too
  ::kill(c.pid, SIGKILL);
}

void Processes::kill(Child& c) {
  signal_kill(c);
  reap(c, true);
}

Member controller_member(const ControllerInstance& inst) {
  Member m;
  m.name = inst.name;
  m.component = instance_kind().name;
  m.controller = true;
  m.inst = inst;
  return m;
}

const LaunchEntry* Launcher::launch_of(const Member& m) const {
  for (const auto& l : sc_.launch)
    for (const auto& c : l.components)
      if (c == m.name ||
          (m.controller &&
           (c == "controllers" || c == sc_.controllers[static_cast<size_t>(m.inst.def)].name)))
        return &l;
  return nullptr;
}

void Launcher::start(Member& m) const {
  lockstep::ProcessOptions po;
  po.component = m.component;
  po.name = m.name;
  po.scenario_path = cfg_.scenario_path;
  po.run_id = cfg_.run_id;
  po.domain = static_cast<uint32_t>(cfg_.domain);
  po.vendor = cfg_.vendors.at(m.component);
  po.steps = sc_.steps;
  po.dds_profile = cfg_.dds_profile;
  po.grant_window = cfg_.grant_window;
  po.record_batch = cfg_.record_batch;
  po.lease = cfg_.lease;
  po.key_file = "-";  // the key on its stdin: on no command line, in no file it must reach
  po.orchestrator = cfg_.orchestrator;
  if (!cfg_.secure_dir.empty()) po.secure_dir = cfg_.secure_dir + "/" + m.name;
  m.child = Child{};
  m.child.name = m.name;
  m.child.vendor = po.vendor;
  const LaunchEntry* l = launch_of(m);
  const std::string exe = l && !l->exe.empty() ? l->exe : cfg_.bin_dir + "/scole-" + m.component;
  if (l && l->join) {
    m.joined = true;
    return;
  }
  // The maneuver has no input but the grants and runs ahead of the chain: off it. Per-node
  // controllers work side by side, each on one actuator's measurement: on every CPU.
  const cpu_set_t* cpus = nullptr;
  if (cfg_.affinity.enabled())
    cpus = component_kind(m.component).ahead_of_chain ? &cfg_.affinity.rest
           : m.controller && m.inst.per_node          ? &cfg_.affinity.all
                                                      : &cfg_.affinity.chain;
  if (cpus != nullptr) m.child.cpus = cpu_list(*cpus);
  // Unique to this start of this member (a restart gets a new one): its Status says which
  // process it is, whatever its pid (a wrapper may fork).
  static std::random_device entropy;
  char token[40];
  std::snprintf(token, sizeof token, "%08x%08x-%d", entropy(), entropy(), ++starts_);
  po.token = m.child.token = token;
  const auto args = lockstep::process_arguments(po);
  const std::string key_line = cfg_.key + "\n";
  if (l) {
    std::string a;
    for (const auto& x : args) a += (a.empty() ? "" : " ") + shell_quote(x);
    std::string cmd = replace_all(l->command, "{exe}", shell_quote(exe));
    cmd = replace_all(cmd, "{args}", a);
    cmd = replace_all(cmd, "{component}", m.name);
    cmd = replace_all(cmd, "{run_id}", cfg_.run_id);
    cmd = replace_all(cmd, "{domain}", std::to_string(cfg_.domain));
    m.child.pid = procs_.spawn("/bin/sh", {"-c", "exec " + cmd}, cpus, &key_line);
  } else {
    m.child.pid = procs_.spawn(exe, args, cpus, &key_line);
  }
  m.child.running = true;
}

}  // namespace scole::distributed
