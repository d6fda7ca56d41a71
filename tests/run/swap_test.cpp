// Controllers swapped, restarted and replaced while a distributed run goes on, and per-node
// controller processes: `scole run` and `scole swap` are started as processes, each test with
// its own DDS domain and its own run registry (SCOLE_RUN_REGISTRY); what a run did is compared
// with the in-process run of the same scenario (a live or fallback swap replayed as a
// [[swap]] at the step it took). Every process a test starts is killed by its PID when the
// test ends, and so is any process left with one of the test's run ids. DDS domains used (one
// per test): 60-70.
#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::string root_dir() { return "/tmp/scole-swap-test-" + std::to_string(::getpid()); }

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

std::string scenario_text(const std::string& name) {
  return read_text(std::string(SCOLE_SOURCE_DIR) + "/scenarios/" + name + ".toml");
}

// The scenario text with its duration set to `steps` samples (a [[swap]] step must lie inside
// the scenario's own run, whatever --steps says).
std::string with_steps(const std::string& text, long long steps) {
  std::istringstream in(text);
  std::string out, line;
  double dt = 0;
  bool done = false;
  std::vector<std::string> lines;
  while (std::getline(in, line)) {
    if (line.rfind("dt_s", 0) == 0) dt = std::stod(line.substr(line.find('=') + 1));
    lines.push_back(line);
  }
  for (auto& l : lines) {
    if (!done && l.rfind("duration_s", 0) == 0) {
      char b[64];
      std::snprintf(b, sizeof b, "duration_s = %.6f", static_cast<double>(steps) * dt);
      l = b;
      done = true;
    }
    out += l + "\n";
  }
  if (!done || !(dt > 0)) ADD_FAILURE() << "no dt_s or duration_s in the scenario";
  return out;
}

std::string swap_entry(long long step, const std::string& from, const std::string& to) {
  return "\n[[swap]]\nstep = " + std::to_string(step) + "\nfrom = \"" + from + "\"\nto = \"" + to +
         "\"\n";
}

// A child process (stdout and stderr to files) with SCOLE_RUN_REGISTRY set; killed (SIGKILL)
// and reaped by the destructor if still running.
class Proc {
 public:
  Proc(const std::vector<std::string>& args, const std::string& registry, const std::string& log)
      : log_(log) {
    std::vector<std::string> a = args;
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e)
      if (std::strncmp(*e, "SCOLE_RUN_REGISTRY=", 19) != 0) env.emplace_back(*e);
    env.push_back("SCOLE_RUN_REGISTRY=" + registry);
    std::vector<char*> envp;
    for (auto& s : env) envp.push_back(s.data());
    envp.push_back(nullptr);
    const std::string out = log + ".out", err = log + ".err";
    pid_ = ::fork();
    if (pid_ == 0) {
      const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(o, STDOUT_FILENO);
      ::dup2(e, STDERR_FILENO);
      ::execve(argv[0], argv.data(), envp.data());
      ::_exit(127);
    }
  }
  ~Proc() { kill(); }
  Proc(const Proc&) = delete;
  Proc& operator=(const Proc&) = delete;
  pid_t pid() const { return pid_; }
  bool running() {
    if (pid_ <= 0) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      rc_ = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
      pid_ = -1;
      return false;
    }
    return true;
  }
  // Exit status, or -1 on timeout (the process is then killed) or a signal.
  int wait(std::chrono::seconds timeout) {
    const auto end = Clock::now() + timeout;
    while (running()) {
      if (Clock::now() > end) {
        kill();
        return -1;
      }
      ::usleep(5000);  // polling a child's exit with a deadline
    }
    return rc_;
  }
  void kill() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
      rc_ = -1;
    }
  }
  std::string out() const { return read_text(log_ + ".out"); }
  std::string err() const { return read_text(log_ + ".err"); }

 private:
  std::string log_;
  pid_t pid_ = -1;
  int rc_ = -1;
};

// Polls `cond` until it holds or `timeout` passes.
template <class F>
bool wait_until(F cond, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (!cond()) {
    if (Clock::now() > end) return false;
    ::usleep(2000);  // polling a condition with a deadline
  }
  return true;
}

std::vector<std::string> cmdline_of(const std::string& pid) {
  std::ifstream f("/proc/" + pid + "/cmdline");
  std::vector<std::string> out;
  for (std::string a; std::getline(f, a, '\0');) out.push_back(a);
  return out;
}

pid_t parent_of(const std::string& pid) {
  std::ifstream f("/proc/" + pid + "/stat");
  std::string line;
  if (!std::getline(f, line)) return -1;
  const auto r = line.rfind(')');
  if (r == std::string::npos) return -1;
  std::istringstream rest(line.substr(r + 2));
  char state;
  pid_t ppid = -1;
  rest >> state >> ppid;
  return state == 'Z' ? -1 : ppid;
}

std::string option(const std::vector<std::string>& argv, const std::string& name) {
  for (size_t i = 0; i + 1 < argv.size(); ++i)
    if (argv[i] == name) return argv[i + 1];
  return "";
}

// Live processes (no zombies) whose command line has --run-id ID for one of `ids`.
std::map<pid_t, std::string> processes_of_runs(const std::set<std::string>& ids) {
  std::map<pid_t, std::string> out;
  DIR* d = ::opendir("/proc");
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    const pid_t pid = static_cast<pid_t>(std::atol(e->d_name));
    if (pid <= 0 || pid == ::getpid()) continue;
    const auto argv = cmdline_of(e->d_name);
    if (argv.empty() || parent_of(e->d_name) < 0) continue;
    if (ids.count(option(argv, "--run-id"))) out[pid] = argv[0] + " " + option(argv, "--instance");
  }
  ::closedir(d);
  return out;
}

// The scole-controller process of run `run_id` running instance `instance`, started by the
// orchestrator `parent`; -1 if there is none.
pid_t controller_pid(pid_t parent, const std::string& run_id, const std::string& instance) {
  pid_t found = -1;
  DIR* d = ::opendir("/proc");
  if (!d) return found;
  while (dirent* e = ::readdir(d)) {
    const pid_t pid = static_cast<pid_t>(std::atol(e->d_name));
    if (pid <= 0) continue;
    const auto argv = cmdline_of(e->d_name);
    if (argv.empty()) continue;
    const std::string exe = argv[0];
    if (exe.size() < 16 || exe.compare(exe.size() - 16, 16, "scole-controller") != 0) continue;
    if (option(argv, "--run-id") == run_id && option(argv, "--instance") == instance &&
        parent_of(e->d_name) == parent)
      found = pid;
  }
  ::closedir(d);
  return found;
}

bool alive(pid_t pid) { return parent_of(std::to_string(pid)) >= 0; }

nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) return nullptr;
  try {
    return nlohmann::json::parse(f);
  } catch (const std::exception&) {
    return nullptr;
  }
}

long long record_rows(const std::string& dir) {
  std::ifstream f(dir + "/record.csv");
  std::string line;
  long long n = -1;  // the header
  while (std::getline(f, line)) ++n;
  return n;
}

struct ShadowRow {
  long long step;
  std::string controller, actuator;
};
std::vector<ShadowRow> shadow_rows(const std::string& dir, bool* exists) {
  std::ifstream f(dir + "/shadow.csv");
  *exists = static_cast<bool>(f);
  std::vector<ShadowRow> out;
  std::string line;
  if (!std::getline(f, line)) return out;  // the header
  while (std::getline(f, line)) {
    std::vector<std::string> c;
    std::istringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) c.push_back(x);
    if (c.size() < 5) {
      ADD_FAILURE() << "shadow.csv: short row " << line;
      continue;
    }
    out.push_back({std::stoll(c[0]), c[2], c[3]});
  }
  return out;
}

const std::vector<std::string> kScole10 = {"shuttle_x",  "shuttle_y",  "shuttle_z",  "shuttle_rx",
                                           "shuttle_ry", "shuttle_rz", "mast_tip_x", "mast_tip_y",
                                           "hub_x",      "hub_y"};

bool is_controller_process(const std::string& component) {
  static const std::set<std::string> others = {"orchestrator", "plant", "sensors", "maneuver",
                                               "actuators"};
  return !others.count(component);
}

class Swap : public ::testing::Test {
 protected:
  void SetUp() override {
    name_ = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = root_dir() + "/" + name_;
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    registry_ = dir_ + "/registry";
  }

  void TearDown() override {
    bool killed = false;
    for (auto& p : procs_)
      if (p->running()) {
        p->kill();
        killed = true;
      }
    procs_.clear();
    // The orchestrators' children die with them; whatever is left is killed here by PID.
    auto left = processes_of_runs(run_ids_);
    if (!left.empty()) {
      wait_until([&] { return processes_of_runs(run_ids_).empty(); }, 3s);
      left = processes_of_runs(run_ids_);
    }
    for (const auto& [pid, what] : left) {
      ::kill(pid, SIGKILL);
      if (!killed) ADD_FAILURE() << "left behind: " << pid << " " << what;
    }
    wait_until([&] { return processes_of_runs(run_ids_).empty(); }, 5s);
    // The records are kept for a test that failed.
    if (!HasFailure()) {
      std::error_code ec;
      std::filesystem::remove_all(dir_, ec);
      std::filesystem::remove(root_dir(), ec);  // if empty
    }
  }

  std::string run_id(const std::string& tag) {
    const std::string id = name_ + "-" + tag + "-" + std::to_string(::getpid());
    run_ids_.insert(id);
    return id;
  }

  std::string out(const std::string& tag) { return dir_ + "/" + tag; }

  Proc& start(const std::vector<std::string>& args, const std::string& log) {
    procs_.push_back(std::make_unique<Proc>(args, registry_, dir_ + "/" + log));
    return *procs_.back();
  }

  // `scole run SCENARIO` distributed, in the background.
  Proc& start_run(const std::string& scenario, const std::string& id, int domain, long long steps,
                  const std::vector<std::string>& extra = {}) {
    std::vector<std::string> a = {SCOLE_EXE, "run", scenario, "--run-id", id, "--out", out(id)};
    a.insert(a.end(), {"--no-dofs", "--no-plots", "--domain", std::to_string(domain)});
    if (steps > 0) a.insert(a.end(), {"--steps", std::to_string(steps)});
    a.insert(a.end(), extra.begin(), extra.end());
    return start(a, id);
  }

  // Runs `scole run SCENARIO` distributed to its end; returns its exit code.
  int run(const std::string& scenario, const std::string& id, int domain, long long steps) {
    Proc& p = start_run(scenario, id, domain, steps);
    const int rc = p.wait(100s);
    EXPECT_EQ(rc, 0) << scenario << ": " << p.out() << p.err();
    return rc;
  }

  // The digest of the in-process run (one per scenario and step count).
  std::string inprocess_digest(const std::string& scenario, long long steps) {
    const std::string key = scenario + "#" + std::to_string(steps);
    auto it = inprocess_.find(key);
    if (it != inprocess_.end()) return it->second;
    const std::string d = out("inprocess-" + std::to_string(inprocess_.size()));
    std::vector<std::string> a = {SCOLE_EXE, "run", scenario,    "--inprocess",
                                  "--out",   d,     "--no-dofs", "--no-plots"};
    if (steps > 0) a.insert(a.end(), {"--steps", std::to_string(steps)});
    Proc& p = start(a, "inprocess-" + std::to_string(inprocess_.size()));
    const int rc = p.wait(100s);
    EXPECT_EQ(rc, 0) << scenario << " in process: " << p.out() << p.err();
    const nlohmann::json j = read_json(d + "/summary.json");
    const std::string digest = rc == 0 && j.is_object() ? j.value("digest", "") : "";
    EXPECT_EQ(digest.size(), 64u) << scenario;
    inprocess_[key] = digest;
    return digest;
  }

  // Waits for the run's registry entry (complete: a JSON object with its id).
  bool wait_registered(Proc& run, const std::string& id) {
    const std::string f = registry_ + "/" + id + ".json";
    const bool ok = wait_until(
        [&] {
          const nlohmann::json j = read_json(f);
          return (j.is_object() && j.value("run_id", "") == id) || !run.running();
        },
        30s);
    return ok && run.running();
  }

  // The run key's file of run `id` (written before any member starts), once it is there.
  std::string wait_for_key(Proc& run, const std::string& id) {
    const std::string f = registry_ + "/" + id + ".key";
    wait_until([&] { return std::filesystem::exists(f) || !run.running(); }, 30s);
    return f;
  }

  // `scole swap --run ID --to TO --json ...`: {exit code, its JSON (null if none)}.
  std::pair<int, nlohmann::json> swap(const std::string& id, const std::string& to,
                                      const std::vector<std::string>& extra = {}) {
    std::vector<std::string> a = {SCOLE_EXE, "swap", "--run", id, "--to", to, "--json"};
    a.insert(a.end(), extra.begin(), extra.end());
    Proc& p = start(a, "swap-" + std::to_string(++swaps_));
    const int rc = p.wait(80s);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(p.out());
    } catch (const std::exception&) {
      ADD_FAILURE() << "scole swap --to " << to << ": no JSON (exit " << rc << "): " << p.out()
                    << p.err();
    }
    return {rc, j};
  }

  std::string name_, dir_, registry_;
  std::set<std::string> run_ids_;
  std::vector<std::unique_ptr<Proc>> procs_;
  std::map<std::string, std::string> inprocess_;
  int swaps_ = 0;
};

// The controller processes of a summary, by component name (restarted ones twice).
std::multiset<std::string> controller_processes(const nlohmann::json& j) {
  std::multiset<std::string> out;
  for (const auto& p : j.value("processes", nlohmann::json::array()))
    if (is_controller_process(p.value("component", ""))) out.insert(p.value("component", ""));
  return out;
}

// Every shadow row is one of udc_nodes' processes' commands, for a step before S.
void expect_shadow_only_before(const std::vector<ShadowRow>& rows, long long S) {
  for (const auto& r : rows) {
    EXPECT_LT(r.step, S) << r.controller << " " << r.actuator;
    EXPECT_EQ(r.controller, "udc_nodes." + r.actuator);
  }
}

// Every component process of the run exited with status 0.
void expect_clean_exits(const nlohmann::json& j) {
  for (const auto& p : j.value("processes", nlohmann::json::array())) {
    if (p.value("component", "") == "orchestrator") continue;
    EXPECT_EQ(p.value("exit", -1000), 0) << p.dump();
  }
}

}  // namespace

// A live swap from natural control to per-node UDC during the 30 deg roll; the run equals the
// scheduled replay of the same swap, in process and distributed.
TEST_F(Swap, LiveSwapNaturalToUdcNodesEqualsItsScheduledReplay) {
  const int domain = 60;
  const long long steps = 4000;
  const std::string scenario = "swap_roll30_natural_to_udc";
  const std::string id = run_id("live");
  // At most 1280 steps/s (a 50 ms record pause per 64 steps): the new controller's processes
  // come up well before the run ends.
  Proc& orch = start_run(scenario, id, domain, steps, {"--record-batch-us", "50000"});
  ASSERT_TRUE(wait_registered(orch, id)) << orch.out() << orch.err();
  auto [rc, reply] = swap(id, "udc_nodes");
  EXPECT_EQ(rc, 0) << reply.dump();
  ASSERT_TRUE(reply.is_object());
  EXPECT_EQ(reply["state"], "done") << reply.dump();
  EXPECT_EQ(reply["from"], "natural");
  EXPECT_EQ(reply["to"], "udc_nodes");
  EXPECT_TRUE(reply.contains("done_after_s")) << reply.dump();
  ASSERT_EQ(orch.wait(100s), 0) << orch.out() << orch.err();

  nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  EXPECT_EQ(j["steps"], steps);
  ASSERT_EQ(j["swaps"].size(), 1u) << j["swaps"].dump();
  nlohmann::json& w = j["swaps"][0];
  EXPECT_EQ(w["from"], "natural");
  EXPECT_EQ(w["to"], "udc_nodes");
  EXPECT_EQ(w["how"], "live");
  const long long S = w["step"];
  EXPECT_EQ(reply["step"], S);
  EXPECT_GT(S, 0);
  EXPECT_LT(S, steps);
  EXPECT_TRUE(j["swaps_refused"].empty()) << j["swaps_refused"].dump();
  std::printf("live swap taken over at step %lld (%.3f s after the request)\n", S,
              reply.value("done_after_s", -1.0));

  // Shadow commands: only the new controller's processes, only before the takeover. (Whether
  // there are any depends on how far the chain got before they came up; see
  // LiveSwapTargetComputesInShadowBeforeTakingOver.)
  bool have_shadow = false;
  const auto rows = shadow_rows(out(id), &have_shadow);
  EXPECT_EQ(j["shadow_rows"], rows.size());
  expect_shadow_only_before(rows, S);
  std::printf("%zu shadow rows before the takeover\n", rows.size());
  // Natural control's process and the ten per-node ones, each ended cleanly.
  std::multiset<std::string> want = {"natural"};
  for (const auto& a : kScole10) want.insert("udc_nodes." + a);
  EXPECT_EQ(controller_processes(j), want);
  expect_clean_exits(j);

  // The replay: the scenario plus [[swap]] at S.
  const std::string replay = dir_ + "/replay.toml";
  write_text(replay,
             with_steps(scenario_text(scenario), steps) + swap_entry(S, "natural", "udc_nodes"));
  EXPECT_EQ(inprocess_digest(replay, -1), j["digest"]);
  EXPECT_NE(inprocess_digest(scenario, steps), j["digest"]) << "the swap changed nothing";
  const std::string id2 = run_id("replay");
  ASSERT_EQ(run(replay, id2, domain, -1), 0);
  nlohmann::json j2 = read_json(out(id2) + "/summary.json");
  ASSERT_TRUE(j2.is_object());
  EXPECT_TRUE(j2["failure"].is_null()) << j2["failure"].dump();
  EXPECT_EQ(j2["digest"], j["digest"]);
  ASSERT_EQ(j2["swaps"].size(), 1u);
  EXPECT_EQ(j2["swaps"][0]["step"], S);
  EXPECT_EQ(j2["swaps"][0]["how"], "scheduled");
}

// A live swap runs the new controller in shadow before it takes over: shadow.csv holds its
// commands for steps before the takeover step. Its processes are started through a launch
// template that takes 0.5 s longer (a slower host), and the swap is asked for once the run is
// under way.
TEST_F(Swap, LiveSwapTargetComputesInShadowBeforeTakingOver) {
  const int domain = 67;
  const long long steps = 6000;
  const std::string text = scenario_text("swap_roll30_natural_to_udc") + R"(
[[launch]]
components = ["udc_nodes"]
command = "sh -c 'sleep 0.5; exec \"$0\" \"$@\"' {exe} {args}"
)";
  const std::string scenario = dir_ + "/slow-start.toml";
  write_text(scenario, text);
  const std::string id = run_id("shadow");
  Proc& orch = start_run(scenario, id, domain, steps, {"--record-batch-us", "50000"});
  ASSERT_TRUE(wait_until([&] { return record_rows(out(id)) >= 300 || !orch.running(); }, 60s));
  ASSERT_TRUE(orch.running()) << orch.out() << orch.err();
  auto [rc, reply] = swap(id, "udc_nodes");
  EXPECT_EQ(rc, 0) << reply.dump();
  ASSERT_EQ(orch.wait(100s), 0) << orch.out() << orch.err();
  nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  ASSERT_EQ(j["swaps"].size(), 1u) << j["swaps"].dump();
  const long long S = j["swaps"][0]["step"];
  EXPECT_EQ(j["swaps"][0]["how"], "live");

  bool have_shadow = false;
  const auto rows = shadow_rows(out(id), &have_shadow);
  EXPECT_TRUE(have_shadow) << "no shadow.csv (swap at step " << S << ")";
  EXPECT_GT(j["shadow_rows"].get<long long>(), 0) << "no shadow command before step " << S;
  EXPECT_EQ(j["shadow_rows"], rows.size());
  expect_shadow_only_before(rows, S);

  const std::string replay = dir_ + "/replay.toml";
  write_text(replay, with_steps(text, steps) + swap_entry(S, "natural", "udc_nodes"));
  EXPECT_EQ(j["digest"], inprocess_digest(replay, -1));
}

// Requests that cannot be met are refused with the reason, and the run goes on as if they had
// not been made.
TEST_F(Swap, RefusedSwapsLeaveTheRunUnchanged) {
  const int domain = 61;
  const long long steps = 6000;
  const std::string scenario = dir_ + "/refused.toml";
  write_text(scenario, scenario_text("swap_roll30_natural_to_udc") + R"(
[[controllers]]
name = "hubs"
type = "udc_decentralized"
R = 0.01
actuators = ["hub_x", "hub_y"]
)");
  const std::string id = run_id("refused");
  // At most 1280 steps/s (a 50 ms record pause per 64 steps): the run outlasts the requests.
  Proc& orch = start_run(scenario, id, domain, steps, {"--record-batch-us", "50000"});
  ASSERT_TRUE(wait_registered(orch, id)) << orch.out() << orch.err();
  struct Ask {
    std::string to;
    std::vector<std::string> extra;
    long long at_step;
    std::vector<std::string> reason;  // parts of the reason
  };
  const std::vector<Ask> asks = {
      {"nosuch", {}, -1, {"unknown controller 'nosuch'"}},
      {"hubs", {}, -1, {"'hubs'", "actuators"}},
      {"udc_nodes", {"--at-step", "1"}, 1, {"step 1 ", "already past"}},
  };
  std::vector<std::string> reasons;
  for (const auto& a : asks) {
    SCOPED_TRACE(a.to);
    auto [rc, reply] = swap(id, a.to, a.extra);
    EXPECT_EQ(rc, 2) << reply.dump();  // refused: exit 2
    ASSERT_TRUE(reply.is_object());
    EXPECT_EQ(reply["state"], "refused") << reply.dump();
    const std::string why = reply.value("reason", "");
    for (const auto& part : a.reason) EXPECT_NE(why.find(part), std::string::npos) << why;
    reasons.push_back(why);
  }
  ASSERT_EQ(orch.wait(100s), 0) << orch.out() << orch.err();

  nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  EXPECT_EQ(j["steps"], steps);
  EXPECT_TRUE(j["swaps"].empty()) << j["swaps"].dump();
  ASSERT_EQ(j["swaps_refused"].size(), asks.size()) << j["swaps_refused"].dump();
  for (size_t i = 0; i < asks.size(); ++i) {
    EXPECT_EQ(j["swaps_refused"][i]["to"], asks[i].to);
    EXPECT_EQ(j["swaps_refused"][i]["at_step"], asks[i].at_step);
    EXPECT_EQ(j["swaps_refused"][i]["reason"], reasons[i]);
  }
  EXPECT_EQ(j["shadow_rows"], 0);
  EXPECT_EQ(controller_processes(j), std::multiset<std::string>{"natural"});
  EXPECT_EQ(j["digest"], inprocess_digest(scenario, steps));
  EXPECT_EQ(j["digest"], inprocess_digest("swap_roll30_natural_to_udc", steps));
}

// A standby that nobody starts ([[launch]] join = true) cannot come up: the swap is refused
// once the swap startup timeout (10 s) has passed, and the run goes on unchanged.
TEST_F(Swap, SwapToAControllerThatNeverComesUpIsRefused) {
  const int domain = 62;
  // Paced to at most 640 steps/s (64 steps per 0.1 s record pause), so the run outlasts the
  // swap startup timeout on any machine.
  const long long steps = 12000;
  const std::string scenario = dir_ + "/never.toml";
  write_text(scenario, scenario_text("fig6_roll30_udc10") + R"(
[[controllers]]
name = "remote"
type = "udc_decentralized"
R = 0.02

[[launch]]
components = ["remote"]
join = true
)");
  const std::string id = run_id("never");
  Proc& orch = start_run(scenario, id, domain, steps, {"--record-batch-us", "100000"});
  ASSERT_TRUE(wait_registered(orch, id)) << orch.out() << orch.err();
  const auto t0 = Clock::now();
  auto [rc, reply] = swap(id, "remote");
  const double took_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("refused after %.1f s: %s\n", took_s, reply.dump().c_str());
  EXPECT_EQ(rc, 2) << reply.dump();  // refused: exit 2
  ASSERT_TRUE(reply.is_object());
  EXPECT_EQ(reply["state"], "refused");
  const std::string why = reply.value("reason", "");
  EXPECT_NE(why.find("'remote' did not come up"), std::string::npos) << why;
  ASSERT_EQ(orch.wait(100s), 0) << orch.out() << orch.err();

  nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  EXPECT_EQ(j["steps"], steps);
  EXPECT_TRUE(j["swaps"].empty()) << j["swaps"].dump();
  ASSERT_EQ(j["swaps_refused"].size(), 1u) << j["swaps_refused"].dump();
  EXPECT_EQ(j["swaps_refused"][0]["to"], "remote");
  EXPECT_EQ(j["swaps_refused"][0]["reason"], why);
  EXPECT_EQ(controller_processes(j), std::multiset<std::string>{"controller"});
  EXPECT_EQ(j["digest"], inprocess_digest(scenario, steps));
}

// [faults] controller = "restart": the controller process killed mid-run is started again and
// the run equals the one without the fault.
TEST_F(Swap, RestartedControllerLeavesTheRunUnchanged) {
  const int domain = 63;
  const long long steps = 8000;
  const std::string scenario = dir_ + "/restart.toml";
  write_text(scenario,
             scenario_text("fig6_roll30_udc10") + "\n[faults]\ncontroller = \"restart\"\n");
  const std::string id = run_id("restart");
  Proc& orch = start_run(scenario, id, domain, steps);
  ASSERT_TRUE(wait_until([&] { return record_rows(out(id)) >= 300 || !orch.running(); }, 60s));
  ASSERT_TRUE(orch.running()) << orch.out() << orch.err();
  const pid_t victim = controller_pid(orch.pid(), id, "controller");
  ASSERT_GT(victim, 0) << "no controller process of " << id;
  const long long at_kill = record_rows(out(id));
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  ASSERT_LT(at_kill, steps - 500) << "the run was nearly over";
  ASSERT_EQ(orch.wait(100s), 0) << orch.out() << orch.err();
  EXPECT_FALSE(alive(victim));

  nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  EXPECT_EQ(j["steps"], steps);
  EXPECT_TRUE(j["swaps"].empty()) << j["swaps"].dump();
  ASSERT_EQ(j["controller_faults"].size(), 1u) << j["controller_faults"].dump();
  nlohmann::json& f = j["controller_faults"][0];
  EXPECT_EQ(f["component"], "controller");
  EXPECT_EQ(f["cause"], "killed by signal 9");
  EXPECT_FALSE(f.contains("fallback")) << f.dump();
  EXPECT_GE(f["step"].get<long long>(), at_kill - 1) << f.dump();
  EXPECT_LT(f["step"].get<long long>(), steps) << f.dump();
  // The killed process and its successor.
  int killed = 0, clean = 0;
  for (const auto& p : j["processes"])
    if (p["component"] == "controller") {
      if (p["pid"] == victim && p["exit"] == -9)
        ++killed;
      else if (p["exit"] == 0)
        ++clean;
    }
  EXPECT_EQ(killed, 1) << j["processes"].dump();
  EXPECT_EQ(clean, 1) << j["processes"].dump();
  EXPECT_EQ(j["digest"], inprocess_digest(scenario, steps));
  EXPECT_EQ(j["digest"], inprocess_digest("fig6_roll30_udc10", steps));
}

// [faults] controller = "fallback": the standby takes over from the step the killed
// controller did not command; the run equals the scheduled replay of that swap.
TEST_F(Swap, FallbackEqualsItsScheduledReplay) {
  const int domain = 64;
  const long long steps = 8000;
  const std::string text = scenario_text("fig6_roll30_udc10") + R"(
[[controllers]]
name = "backup"
type = "udc_decentralized"
R = 0.02

[faults]
controller = "fallback"
fallback = "backup"
)";
  const std::string scenario = dir_ + "/fallback.toml";
  write_text(scenario, text);
  const std::string id = run_id("fallback");
  Proc& orch = start_run(scenario, id, domain, steps);
  ASSERT_TRUE(wait_until([&] { return record_rows(out(id)) >= 300 || !orch.running(); }, 60s));
  ASSERT_TRUE(orch.running()) << orch.out() << orch.err();
  const pid_t victim = controller_pid(orch.pid(), id, "controller");
  ASSERT_GT(victim, 0) << "no controller process of " << id;
  const long long at_kill = record_rows(out(id));
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  ASSERT_LT(at_kill, steps - 500) << "the run was nearly over";
  ASSERT_EQ(orch.wait(100s), 0) << orch.out() << orch.err();

  nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  EXPECT_EQ(j["steps"], steps);
  ASSERT_EQ(j["swaps"].size(), 1u) << j["swaps"].dump();
  nlohmann::json& w = j["swaps"][0];
  EXPECT_EQ(w["from"], "controller");
  EXPECT_EQ(w["to"], "backup");
  EXPECT_EQ(w["how"], "fallback");
  const long long Q = w["step"];
  EXPECT_GE(Q, at_kill - 1);
  EXPECT_LT(Q, steps);
  ASSERT_EQ(j["controller_faults"].size(), 1u) << j["controller_faults"].dump();
  nlohmann::json& f = j["controller_faults"][0];
  EXPECT_EQ(f["component"], "controller");
  EXPECT_EQ(f["cause"], "killed by signal 9");
  EXPECT_EQ(f["fallback"], "backup");
  std::printf("killed at row %lld, fallback from step %lld\n", at_kill, Q);

  const std::string replay = dir_ + "/fallback-replay.toml";
  write_text(replay, with_steps(text, steps) + swap_entry(Q, "controller", "backup"));
  EXPECT_EQ(j["digest"], inprocess_digest(replay, -1));
  EXPECT_NE(j["digest"], inprocess_digest(scenario, steps)) << "the fallback changed nothing";
}

// Per-node controller processes: ten for per-node UDC, one plus four for the mixed scenario;
// both equal their in-process runs.
TEST_F(Swap, PerNodeEqualsInprocess) {
  const std::string scenario = "fig6_roll30_udc10_pernode";
  const std::string id = run_id("pernode");
  ASSERT_EQ(run(scenario, id, 65, -1), 0);
  nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  EXPECT_EQ(j["digest"], inprocess_digest(scenario, -1));
  EXPECT_EQ(j["digest"], inprocess_digest("fig6_roll30_udc10", -1));
  std::multiset<std::string> want;
  for (const auto& a : kScole10) want.insert("udc." + a);
  EXPECT_EQ(controller_processes(j), want);
  EXPECT_EQ(controller_processes(j).size(), 10u);
  expect_clean_exits(j);
}

TEST_F(Swap, MixedCentralizedAndPerNodeEqualsInprocess) {
  const std::string scenario = "mix_roll30_shuttle_udc_thrusters_pernode";
  const std::string id = run_id("mix");
  ASSERT_EQ(run(scenario, id, 66, -1), 0);
  nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  EXPECT_EQ(j["digest"], inprocess_digest(scenario, -1));
  const std::multiset<std::string> want = {"shuttle", "thrusters.mast_tip_x",
                                           "thrusters.mast_tip_y", "thrusters.hub_x",
                                           "thrusters.hub_y"};
  EXPECT_EQ(controller_processes(j), want);
  EXPECT_EQ(controller_processes(j).size(), 5u);
  expect_clean_exits(j);
}

// A component started by someone else joins the run by its id: the orchestrator starts the
// others and waits for it (a [[launch]] join entry); the run is the same as the in-process one.
TEST_F(Swap, JoinedControllerEqualsInprocess) {
  const int domain = 68;
  const long long steps = 300;
  const std::string scenario = dir_ + "/join.toml";
  write_text(scenario, scenario_text("fig6_roll30_udc10") + R"(
[[launch]]
components = ["controller"]
join = true
)");
  const std::string id = run_id("join");
  Proc& orch = start_run(scenario, id, domain, steps);
  const std::string bin = std::filesystem::path(SCOLE_EXE).parent_path().string();
  // Given the run key's file (its path only: the key stays off the command line).
  const std::string key = wait_for_key(orch, id);
  Proc& ctl = start({bin + "/scole-controller", "--scenario", scenario, "--run-id", id, "--domain",
                     std::to_string(domain), "--dds", "cyclone", "--steps", std::to_string(steps),
                     "--instance", "controller", "--key-file", key},
                    "joined-controller");
  ASSERT_EQ(orch.wait(100s), 0) << orch.out() << orch.err();
  EXPECT_EQ(ctl.wait(30s), 0) << ctl.out() << ctl.err();
  const nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  EXPECT_EQ(j["digest"], inprocess_digest(scenario, steps));
  for (const auto& p : j["processes"])
    EXPECT_NE(p["component"], "controller") << "not started here";
}

// Twelve per-node processes over Fast DDS alone: 17 participants, keyed topics with more
// than Fast DDS's default 10 instances per endpoint (the status of every process).
TEST_F(Swap, TwelvePerNodeOverFastDdsEqualsInprocess) {
  const std::string scenario = "fig12_roll180_udc12_pernode";
  const std::string id = run_id("pernode-fastdds");
  const long long steps = 300;
  Proc& p = start_run(scenario, id, 69, steps, {"--dds", "fastdds"});
  ASSERT_EQ(p.wait(100s), 0) << p.out() << p.err();
  nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  EXPECT_EQ(j["digest"], inprocess_digest(scenario, steps));
  EXPECT_EQ(j["digest"], inprocess_digest("fig12_roll180_udc12", steps));
  EXPECT_EQ(controller_processes(j).size(), 12u);
  expect_clean_exits(j);
}

// There and back: natural -> per-node UDC -> natural again (new processes for natural control
// once the old one has retired); the replay with both swaps gives the same digest.
TEST_F(Swap, LiveSwapThereAndBackEqualsItsReplay) {
  const int domain = 70;
  const long long steps = 8000;
  const std::string scenario = "swap_roll30_natural_to_udc";
  const std::string id = run_id("back");
  Proc& orch = start_run(scenario, id, domain, steps, {"--record-batch-us", "50000"});
  ASSERT_TRUE(wait_registered(orch, id)) << orch.out() << orch.err();
  auto [rc1, r1] = swap(id, "udc_nodes");
  ASSERT_EQ(rc1, 0) << r1.dump();
  // The old process ends at its retirement step; until it has, swapping it back is refused
  // with that reason.
  int rc2 = -1;
  nlohmann::json r2;
  const auto end = Clock::now() + 30s;
  do {
    std::tie(rc2, r2) = swap(id, "natural");
  } while (rc2 != 0 && r2.value("reason", "").find("still retiring") != std::string::npos &&
           Clock::now() < end);
  ASSERT_EQ(rc2, 0) << r2.dump();
  ASSERT_EQ(orch.wait(100s), 0) << orch.out() << orch.err();
  nlohmann::json j = read_json(out(id) + "/summary.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  ASSERT_EQ(j["swaps"].size(), 2u) << j["swaps"].dump();
  const long long S1 = j["swaps"][0]["step"], S2 = j["swaps"][1]["step"];
  EXPECT_EQ(j["swaps"][1]["from"], "udc_nodes");
  EXPECT_EQ(j["swaps"][1]["to"], "natural");
  EXPECT_LT(S1, S2);
  const std::string replay = dir_ + "/replay.toml";
  write_text(replay, with_steps(scenario_text(scenario), steps) +
                         swap_entry(S1, "natural", "udc_nodes") +
                         swap_entry(S2, "udc_nodes", "natural"));
  EXPECT_EQ(j["digest"], inprocess_digest(replay, -1));
  expect_clean_exits(j);
}
