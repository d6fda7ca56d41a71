// The distributed run against the in-process one: equal digests over each vendor combination,
// repeated, under load and two runs at once; kill -9 and a stall of each kind of component
// (the maneuver process too); bad samples rejected; a run whose record cannot be written
// ends every process it started and leaves no registry entry. `scole run` is started as a process;
// every process a test starts is killed by its PID when the test ends. DDS domains used (one per
// test): 200-227 and 230 (228-229: the netns tests), 79 (--pin-chain), 72-73 (the measurements and
// commands recorded by a distributed run against the in-process run's), 58 (the bench's bare ring),
// 78 (the cost files).
#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// A child process; killed (SIGKILL) and reaped by the destructor if still running.
class Proc {
 public:
  // before_exec runs in the child (limits, environment).
  explicit Proc(const std::vector<std::string>& args, void (*before_exec)() = nullptr) {
    std::vector<std::string> a = args;
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      if (before_exec) before_exec();
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, STDOUT_FILENO);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  // A busy loop (load on one core).
  static Proc busy() { return Proc(); }
  ~Proc() { kill(); }
  Proc(Proc&& o) noexcept : pid_(o.pid_) { o.pid_ = -1; }
  Proc(const Proc&) = delete;
  pid_t pid() const { return pid_; }
  // Exit status, or -1 on timeout (the process is then killed) or a signal.
  int wait(std::chrono::seconds timeout) {
    const auto end = Clock::now() + timeout;
    int st = 0;
    while (::waitpid(pid_, &st, WNOHANG) == 0) {
      if (Clock::now() > end) {
        kill();
        return -1;
      }
      ::usleep(5000);  // polling a child's exit with a deadline
    }
    pid_ = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  void kill() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }

 private:
  Proc() : pid_(::fork()) {
    if (pid_ == 0) {
      volatile unsigned long x = 0;
      for (;;) x = x + 1;
    }
  }
  pid_t pid_ = -1;
};

std::string out_dir(const std::string& name) {
  const std::string d = "/tmp/scole-dist-test-" + std::to_string(::getpid()) + "/" + name;
  std::filesystem::remove_all(d);
  return d;
}

bool scenario_exists(const std::string& s) {
  return std::filesystem::exists(std::string(SCOLE_SOURCE_DIR) + "/scenarios/" + s + ".toml");
}

nlohmann::json summary(const std::string& dir) {
  std::ifstream f(dir + "/summary.json");
  if (!f) return nullptr;
  return nlohmann::json::parse(f);
}

std::vector<std::string> run_args(const std::string& scenario, const std::string& dir,
                                  const std::vector<std::string>& extra) {
  std::vector<std::string> a = {SCOLE_EXE, "run", scenario, "--out", dir, "--no-dofs"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Runs `scole run` to the end; returns {exit code, summary}.
std::pair<int, nlohmann::json> run(const std::string& scenario, const std::string& dir,
                                   const std::vector<std::string>& extra) {
  Proc p(run_args(scenario, dir, extra));
  const int rc = p.wait(80s);
  return {rc, summary(dir)};
}

std::map<std::string, std::string> g_inprocess;  // scenario -> digest
std::string inprocess_digest(const std::string& scenario) {
  auto it = g_inprocess.find(scenario);
  if (it != g_inprocess.end()) return it->second;
  const std::string dir = out_dir("inproc-" + scenario);
  auto [rc, j] = run(scenario, dir, {"--inprocess"});
  const std::string d = rc == 0 && j.is_object() ? j["digest"].get<std::string>() : "";
  g_inprocess[scenario] = d;
  return d;
}

void expect_equal_digest(const std::string& scenario, const std::string& dds, int domain) {
  const std::string ref = inprocess_digest(scenario);
  if (ref.empty())
    GTEST_SKIP() << scenario << " does not run in process (controller not there yet?)";
  const std::string dir = out_dir(scenario + "-" + dds + "-" + std::to_string(domain));
  auto [rc, j] = run(scenario, dir, {"--dds", dds, "--domain", std::to_string(domain)});
  ASSERT_EQ(rc, 0) << scenario << " over " << dds;
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["failure"].is_null()) << j["failure"].dump();
  EXPECT_EQ(j["digest"], ref) << scenario << " over " << dds;
  EXPECT_EQ(j["transport"], dds);
  EXPECT_EQ(j["rejected"], 0);
}

// The PIDs of the processes whose parent is `parent`, by executable name (comm).
std::map<std::string, pid_t> children_of(pid_t parent) {
  std::map<std::string, pid_t> out;
  DIR* d = ::opendir("/proc");
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    const pid_t pid = static_cast<pid_t>(std::atol(e->d_name));
    if (pid <= 0) continue;
    std::ifstream f("/proc/" + std::string(e->d_name) + "/stat");
    std::string line;
    if (!std::getline(f, line)) continue;
    const auto l = line.find('('), r = line.rfind(')');
    if (l == std::string::npos || r == std::string::npos) continue;
    const std::string comm = line.substr(l + 1, r - l - 1);
    std::istringstream rest(line.substr(r + 2));
    char state;
    pid_t ppid;
    rest >> state >> ppid;
    if (ppid == parent) out[comm] = pid;
  }
  ::closedir(d);
  return out;
}

bool alive(pid_t pid) {
  // Gone, or at most a zombie nobody can run.
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(f, line)) return false;
  const auto r = line.rfind(')');
  return r != std::string::npos && line.size() > r + 2 && line[r + 2] != 'Z';
}

long long record_rows(const std::string& dir, size_t* bad_lines = nullptr) {
  std::ifstream f(dir + "/record.csv");
  std::string line;
  long long n = -1;  // the header
  size_t commas = std::string::npos;
  size_t bad = 0;
  while (std::getline(f, line)) {
    const size_t c = static_cast<size_t>(std::count(line.begin(), line.end(), ','));
    if (commas == std::string::npos)
      commas = c;
    else if (c != commas)
      ++bad;
    ++n;
  }
  if (bad_lines) *bad_lines = bad;
  return n;
}

// Starts a long run, kills (or stops) `component` once `rows` steps are recorded.
void fault_test(const std::string& component, int sig, int domain) {
  const std::string dir = out_dir("fault-" + component + "-" + std::to_string(sig));
  const long long steps = 30000;
  Proc orch(run_args("fig5_roll30_none", dir,
                     {"--domain", std::to_string(domain), "--steps", std::to_string(steps)}));
  const auto end = Clock::now() + 40s;
  while (record_rows(dir) < 300 && Clock::now() < end) ::usleep(2000);
  ASSERT_GE(record_rows(dir), 300) << "the run did not start";
  auto kids = children_of(orch.pid());
  std::string comm = "scole-" + component;
  comm = comm.substr(0, 15);  // the kernel's comm is 15 characters
  ASSERT_EQ(kids.count(comm), 1u) << comm;
  ASSERT_EQ(kids.size(), 5u);
  const long long at_kill = record_rows(dir);
  ::kill(kids[comm], sig);
  const auto t0 = Clock::now();
  const int rc = orch.wait(30s);
  const double detect_s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_NE(rc, 0);
  EXPECT_NE(rc, -1) << "the orchestrator did not end";
  EXPECT_LT(detect_s, sig == SIGKILL ? 5.0 : 8.0);
  for (const auto& [name, pid] : kids) EXPECT_FALSE(alive(pid)) << name << " left behind";
  if (sig == SIGSTOP) ::kill(kids[comm], SIGCONT);
  const nlohmann::json j = summary(dir);
  ASSERT_TRUE(j.is_object());
  ASSERT_TRUE(j["failure"].is_object());
  EXPECT_EQ(j["failure"]["component"], component) << j["failure"].dump();
  const long long step = j["failure"]["step"];
  EXPECT_GE(step, at_kill - 1) << j["failure"].dump();
  // One step is in flight: PlantState(P) is the last recorded, so the plant failed to deliver
  // P + 1 and the others their output of step P.
  EXPECT_EQ(step, j["steps"].get<long long>() + (component == "plant" ? 1 : 0))
      << j["failure"].dump();
  EXPECT_LE(step, steps);
  size_t bad = 0;
  const long long rows = record_rows(dir, &bad);
  EXPECT_EQ(bad, 0u) << "record.csv rows of unequal length";
  EXPECT_EQ(rows, j["steps"].get<long long>() + 1);
  EXPECT_GE(rows, at_kill);
}

}  // namespace

TEST(Distributed, Fig5CycloneEqualsInprocess) {
  expect_equal_digest("fig5_roll30_none", "cyclone", 200);
}
TEST(Distributed, Fig5FastDdsEqualsInprocess) {
  expect_equal_digest("fig5_roll30_none", "fastdds", 201);
}
TEST(Distributed, Fig5MixedEqualsInprocess) {
  expect_equal_digest("fig5_roll30_none", "mixed", 202);
}

TEST(Distributed, PaperScenariosEqualInprocess) {
  int domain = 203;
  for (const char* s :
       {"fig6_roll30_udc10", "fig7_roll30_natural_distributed", "fig12_roll180_udc10"}) {
    if (!scenario_exists(s)) continue;
    SCOPED_TRACE(s);
    if (inprocess_digest(s).empty()) continue;  // its controller is not there yet
    for (const char* v : {"cyclone", "fastdds", "mixed"}) expect_equal_digest(s, v, domain++);
  }
}

TEST(Distributed, ThreeRepeatsEqual) {
  for (int i = 0; i < 3; ++i) expect_equal_digest("fig5_roll30_none", "cyclone", 212);
}

TEST(Distributed, EqualUnderLoad) {
  Proc a = Proc::busy(), b = Proc::busy();
  expect_equal_digest("fig5_roll30_none", "cyclone", 213);
  expect_equal_digest("fig5_roll30_none", "mixed", 214);
}

TEST(Distributed, TwoRunsAtOnce) {
  const std::string ref = inprocess_digest("fig5_roll30_none");
  const std::string d1 = out_dir("twice-1"), d2 = out_dir("twice-2");
  // Default domain choice: each run locks its own domain in 100..149.
  Proc p1(run_args("fig5_roll30_none", d1, {}));
  Proc p2(run_args("fig5_roll30_none", d2, {"--dds", "fastdds"}));
  EXPECT_EQ(p1.wait(80s), 0);
  EXPECT_EQ(p2.wait(80s), 0);
  const auto j1 = summary(d1), j2 = summary(d2);
  ASSERT_TRUE(j1.is_object() && j2.is_object());
  EXPECT_EQ(j1["digest"], ref);
  EXPECT_EQ(j2["digest"], ref);
  EXPECT_NE(j1["dds_domain"], j2["dds_domain"]);
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// What the controllers saw (measurements.csv) and gave (commands.csv), recorded by the
// distributed run's recorder from the DDS topics, byte for byte the in-process run's.
void expect_equal_measurements(const std::string& scenario, int domain) {
  const std::string steps = "200";
  const std::string a = out_dir("meas-inproc-" + scenario), b = out_dir("meas-cyclone-" + scenario);
  auto [rc1, j1] = run(scenario, a, {"--inprocess", "--steps", steps, "--no-plots"});
  ASSERT_EQ(rc1, 0);
  auto [rc2, j2] =
      run(scenario, b, {"--domain", std::to_string(domain), "--steps", steps, "--no-plots"});
  ASSERT_EQ(rc2, 0);
  EXPECT_EQ(j1["digest"], j2["digest"]);
  for (const char* f : {"/measurements.csv", "/commands.csv"}) {
    const std::string x = file_text(a + f), y = file_text(b + f);
    EXPECT_GT(std::count(x.begin(), x.end(), '\n'), 200 - 1) << f;
    EXPECT_TRUE(x == y) << scenario << f << " differs between the in-process and the Cyclone run";
  }
}

TEST(Distributed, MeasurementsEqualInprocess) {
  expect_equal_measurements("fig6_roll30_udc10", 72);
}
TEST(Distributed, MeasurementsEqualInprocessPerNodeMix) {
  expect_equal_measurements("mix_roll30_shuttle_udc_thrusters_pernode", 73);
}

TEST(Distributed, BadSamplesRejected) {
  // 4000 steps: time for the writer of bad samples, which joins domain 215 only once every
  // component is ready, to match and write while the run goes on.
  const std::string steps = "4000";
  auto [rc_ref, j_ref] =
      run("fig5_roll30_none", out_dir("bad-inproc"), {"--inprocess", "--steps", steps});
  ASSERT_EQ(rc_ref, 0);
  const std::string ref = j_ref["digest"];
  const std::string dir = out_dir("bad");
  const std::string run_id = "bad-samples-" + std::to_string(::getpid());
  Proc bad({BAD_SAMPLES_EXE, std::string(SCOLE_SOURCE_DIR) + "/scenarios/fig5_roll30_none.toml",
            "215", run_id, "70"});
  auto [rc, j] =
      run("fig5_roll30_none", dir, {"--domain", "215", "--run-id", run_id, "--steps", steps});
  ASSERT_EQ(rc, 0);
  EXPECT_EQ(bad.wait(10s), 0) << "the components did not report 12 rejected samples";
  // 4 bad measurements (another run, NaN, wrong length, a step already done), 4 commands and
  // 4 maneuver commands.
  EXPECT_EQ(j["rejected"], 12);
  EXPECT_EQ(j["digest"], ref);
}

TEST(Distributed, KillPlant) { fault_test("plant", SIGKILL, 216); }
TEST(Distributed, KillSensors) { fault_test("sensors", SIGKILL, 217); }
TEST(Distributed, KillController) { fault_test("controller", SIGKILL, 218); }
TEST(Distributed, KillActuators) { fault_test("actuators", SIGKILL, 219); }
TEST(Distributed, StalledSensors) { fault_test("sensors", SIGSTOP, 220); }
TEST(Distributed, StalledActuators) { fault_test("actuators", SIGSTOP, 221); }
TEST(Distributed, StalledController) { fault_test("controller", SIGSTOP, 223); }
TEST(Distributed, StalledPlant) { fault_test("plant", SIGSTOP, 224); }
TEST(Distributed, KillManeuver) { fault_test("maneuver", SIGKILL, 225); }
TEST(Distributed, StalledManeuver) { fault_test("maneuver", SIGSTOP, 226); }

TEST(Distributed, ManeuverProcessInSummary) {
  const std::string dir = out_dir("maneuver-procs");
  auto [rc, j] =
      run("fig5_roll30_none", dir, {"--dds", "mixed", "--domain", "227", "--steps", "50"});
  ASSERT_EQ(rc, 0);
  ASSERT_TRUE(j.is_object());
  std::map<std::string, std::string> vendor;
  for (const auto& p : j["processes"]) vendor[p["component"]] = p["vendor"];
  EXPECT_EQ(vendor.size(), 6u);
  EXPECT_EQ(vendor["maneuver"], "fastdds");
  EXPECT_EQ(vendor["plant"], "cyclone");
}

// The CPUs of a kernel CPU list ("0", "1-3", "0,2-3").
std::set<int> cpu_set_of(const std::string& list) {
  std::set<int> out;
  std::stringstream in(list);
  std::string part;
  while (std::getline(in, part, ',')) {
    const auto dash = part.find('-');
    const int a = std::stoi(part.substr(0, dash));
    const int b = dash == std::string::npos ? a : std::stoi(part.substr(dash + 1));
    for (int i = a; i <= b; ++i) out.insert(i);
  }
  return out;
}

// --pin-chain 0: the plant and the controller run on CPU 0 only, the maneuver on every other CPU
// this test may use, as each one's /proc/self/status says (a [[launch]] wrapper writes it, then
// execs the component); the digest is the in-process run's.
TEST(Distributed, PinChainBindsTheChainToItsCpuAndTheRestElsewhere) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  ASSERT_EQ(::sched_getaffinity(0, sizeof allowed, &allowed), 0);
  if (CPU_COUNT(&allowed) < 2 || !CPU_ISSET(0, &allowed)) GTEST_SKIP() << "needs CPU 0 and another";
  std::set<int> rest;
  for (int i = 1; i < CPU_SETSIZE; ++i)
    if (CPU_ISSET(i, &allowed)) rest.insert(i);
  const std::string scenario = "fig6_roll30_udc10";
  const std::string ref = inprocess_digest(scenario);
  ASSERT_FALSE(ref.empty());
  const std::string dir = out_dir("pin-chain");
  std::filesystem::create_directories(dir);
  {
    std::ifstream in(std::string(SCOLE_SOURCE_DIR) + "/scenarios/" + scenario + ".toml");
    std::ofstream out(dir + "/" + scenario + ".toml");
    out << in.rdbuf()
        << "\n[[launch]]\ncomponents = [\"plant\", \"maneuver\", \"controllers\"]\n"
           "command = \"sh -c 'grep Cpus_allowed_list /proc/self/status > "
        << dir << "/{component}.cpus; exec \\\"$0\\\" \\\"$@\\\"' {exe} {args}\"\n";
  }
  auto [rc, j] =
      run(dir + "/" + scenario + ".toml", dir + "/out", {"--pin-chain", "0", "--domain", "79"});
  ASSERT_EQ(rc, 0);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["digest"], ref);
  auto cpus_of = [&](const std::string& name) {
    std::ifstream f(dir + "/" + name + ".cpus");
    std::string key, list;
    f >> key >> list;
    EXPECT_EQ(key, "Cpus_allowed_list:") << name;
    return cpu_set_of(list);
  };
  EXPECT_EQ(cpus_of("plant"), std::set<int>{0});
  EXPECT_EQ(cpus_of("maneuver"), rest);
  int controllers = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (e.path().extension() != ".cpus" || f == "plant.cpus" || f == "maneuver.cpus") continue;
    EXPECT_EQ(cpus_of(e.path().stem().string()), std::set<int>{0}) << f;
    ++controllers;
  }
  EXPECT_EQ(controllers, 1);
  ASSERT_TRUE(j["pin_chain"].is_object());
  EXPECT_EQ(j["pin_chain"]["chain"], "0");
  EXPECT_EQ(cpu_set_of(j["pin_chain"]["rest"]), rest);
  for (const auto& p : j["processes"]) {
    if (p["component"] == "orchestrator") continue;
    EXPECT_EQ(cpu_set_of(p["cpus"]), p["component"] == "maneuver" ? rest : std::set<int>{0})
        << p.dump();
  }
}

TEST(Distributed, BadOptionRefusedBeforeStart) {
  auto [rc, j] = run("fig5_roll30_none", out_dir("badopt"), {"--dds", "opensplice"});
  EXPECT_EQ(rc, 2);
  auto [rc2, j2] = run("no_such_scenario", out_dir("badopt2"), {"--domain", "222"});
  EXPECT_EQ(rc2, 2);
}

// The record cannot be written past 4 MB (RLIMIT_FSIZE, SIGXFSZ ignored: the write fails with
// EFBIG), so the orchestrator throws in its stepping loop, some 4000 steps in. Every process
// it started must be ended and reaped by it (this test is their subreaper: one left to die by
// its parent-death signal would be our zombie, its PID still there), and the run's registry
// entry removed. A failed write of an output is a failed run: exit 4.
void limit_record_size() {
  const rlimit lim{4 << 20, 4 << 20};
  ::setrlimit(RLIMIT_FSIZE, &lim);
  ::signal(SIGXFSZ, SIG_IGN);
}

TEST(Distributed, RecordWriteFailureEndsEveryProcess) {
  const std::string dir = out_dir("write-fails");
  const std::string registry = out_dir("write-fails-registry");
  std::filesystem::create_directories(registry);
  // The user's alone: a registry others may write is refused.
  std::filesystem::permissions(registry, std::filesystem::perms::owner_all);
  ::setenv("SCOLE_RUN_REGISTRY", registry.c_str(), 1);
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  const std::string run_id = "write-fails-" + std::to_string(::getpid());
  const std::string entry = registry + "/" + run_id + ".json";
  Proc orch(run_args("fig5_roll30_none", dir,
                     {"--domain", "230", "--steps", "30000", "--run-id", run_id}),
            limit_record_size);
  const auto end = Clock::now() + 40s;
  while ((record_rows(dir) < 300 || !std::filesystem::exists(entry)) && Clock::now() < end)
    ::usleep(2000);  // polling the record's growth with a deadline
  ASSERT_GE(record_rows(dir), 300) << "the run did not start";
  ASSERT_TRUE(std::filesystem::exists(entry));
  const auto kids = children_of(orch.pid());
  ASSERT_EQ(kids.size(), 5u);
  EXPECT_EQ(orch.wait(60s), 4) << "the orchestrator did not fail on the write (exit 4)";
  EXPECT_LT(record_rows(dir), 30000);
  for (const auto& [name, pid] : kids) {
    EXPECT_FALSE(alive(pid)) << name << " left running";
    errno = 0;
    EXPECT_TRUE(::kill(pid, 0) != 0 && errno == ESRCH) << name << " not reaped by the orchestrator";
    ::waitpid(pid, nullptr, WNOHANG);
  }
  EXPECT_FALSE(std::filesystem::exists(entry)) << "registry entry left behind";
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
}

// The bench's bare ring (scole-ring): three members over each vendor combination pass the
// token for 2 timed segments of 50 laps; each member takes and writes one sample a lap and
// member 0 reports the time of each segment. DDS domain 58.
TEST(Ring, ThreeMembersLapOverEachVendorCombination) {
  const std::string exe = std::filesystem::path(SCOLE_EXE).parent_path().string() + "/scole-ring";
  const std::vector<std::vector<std::string>> combos = {{"cyclone", "cyclone", "cyclone"},
                                                        {"fastdds", "fastdds", "fastdds"},
                                                        {"cyclone", "fastdds", "fastdds"}};
  for (const auto& vendors : combos) {
    const std::string dir = out_dir("ring-" + vendors[0] + "-" + vendors[2]);
    std::filesystem::create_directories(dir);
    std::vector<Proc> members;
    for (size_t i = 0; i < vendors.size(); ++i)
      members.emplace_back(std::vector<std::string>{
          exe, "--index", std::to_string(i), "--size", std::to_string(vendors.size()), "--vendor",
          vendors[i], "--domain", "58", "--dof", "144", "--laps", "50", "--repeats", "2", "--out",
          dir + "/" + std::to_string(i) + ".json"});
    for (auto& m : members) ASSERT_EQ(m.wait(60s), 0) << vendors[0] << "," << vendors[2];
    for (size_t i = 0; i < vendors.size(); ++i) {
      std::ifstream f(dir + "/" + std::to_string(i) + ".json");
      const nlohmann::json j = nlohmann::json::parse(f);
      EXPECT_EQ(j["vendor"], vendors[i]);
      EXPECT_EQ(j["laps"], 100);
      // One sample a lap each way (the stop token at the end counts once more).
      EXPECT_GE(j["taken"].get<long long>(), 100);
      EXPECT_LE(j["taken"].get<long long>(), 102);
      EXPECT_GE(j["written"].get<long long>(), 100);
      EXPECT_LE(j["written"].get<long long>(), 102);
      EXPECT_GT(j["cpu_us"].get<double>(), 0.0);
      if (i == 0) {
        ASSERT_EQ(j["us_per_lap"].size(), 2u);
        for (const auto& us : j["us_per_lap"]) EXPECT_GT(us.get<double>(), 0.0);
      } else {
        EXPECT_FALSE(j.contains("us_per_lap"));
      }
    }
  }
}

// The per-step cost files of a run (lockstep/cost.hpp) over each vendor: one per process,
// and with SCOLE_COST_SPLIT=1 the split of each process's CPU, which adds up (the main
// thread's compute, writes and takes within its CPU, the main thread within the process's).
// Without SCOLE_COST_SPLIT, no split. DDS domain 78.
TEST(Cost, SplitOfEachProcessAddsUp) {
  for (const bool split : {true, false}) {
    const std::string dir = out_dir(std::string("cost-") + (split ? "split" : "plain"));
    const std::string costs = dir + "-cost";
    std::filesystem::remove_all(costs);
    std::filesystem::create_directories(costs);
    ::setenv("SCOLE_COST_DIR", costs.c_str(), 1);
    if (split) ::setenv("SCOLE_COST_SPLIT", "1", 1);
    auto [rc, j] =
        run("fig6_roll30_udc10", dir, {"--dds", "cyclone", "--domain", "78", "--steps", "300"});
    ::unsetenv("SCOLE_COST_DIR");
    ::unsetenv("SCOLE_COST_SPLIT");
    ASSERT_EQ(rc, 0);
    std::map<std::string, nlohmann::json> by_name;
    for (const auto& e : std::filesystem::directory_iterator(costs)) {
      std::ifstream f(e.path());
      const nlohmann::json c = nlohmann::json::parse(f);
      by_name[c["name"].get<std::string>()] = c;
    }
    for (const char* name :
         {"orchestrator", "plant", "sensors", "controller", "actuators", "maneuver"})
      ASSERT_EQ(by_name.count(name), 1u) << name;
    for (const auto& [name, c] : by_name) {
      EXPECT_GT(c["steps"].get<long long>(), 0) << name;
      EXPECT_GT(c["cpu_us"].get<double>(), 0.0) << name;
      if (!split) {
        EXPECT_FALSE(c.contains("main_thread_cpu_us")) << name;
        continue;
      }
      const double all = c["cpu_us"].get<double>(), main = c["main_thread_cpu_us"].get<double>();
      const double compute = c["compute_cpu_us"].get<double>(),
                   write = c["write_cpu_us"].get<double>(), take = c["take_cpu_us"].get<double>();
      EXPECT_GT(main, 0.0) << name;
      EXPECT_LE(main, all + 1000.0) << name;  // getrusage counts in us, and ticks
      EXPECT_GE(compute, 0.0) << name;
      EXPECT_GE(write, 0.0) << name;
      EXPECT_GE(take, 0.0) << name;
      EXPECT_LE(compute + write + take, main + 1.0) << name;
      if (name == "orchestrator") {
        EXPECT_EQ(compute, 0.0);  // it computes no step
        EXPECT_GT(take, 0.0);     // the recorder takes every chain sample
      } else {
        EXPECT_GT(write, 0.0) << name;  // a sample a step
      }
      if (name == "plant") {
        EXPECT_GT(compute, 0.0);  // the dynamics
      }
    }
  }
}
