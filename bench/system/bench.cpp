#include "bench/system/bench.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "common/dds/config.hpp"
#include "common/lockstep/lockstep.hpp"
#include "nodes/actuators/actuator_samples.hpp"
#include "nodes/components.hpp"
#include "nodes/plant/plant_samples.hpp"
#include "run/affinity.hpp"
#include "run/distributed.hpp"
#include "run/inprocess.hpp"
#include "scenario/setup.hpp"

namespace scole::distributed {

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr const char* kPing = "bench/ping";
constexpr const char* kPong = "bench/pong";

// Ping-pong of PlantState samples of `dof` doubles per vector with a `scole bench-pong`
// process; returns the mean round trip in microseconds.
double roundtrip_us(dds::Vendor ping_vendor, dds::Vendor pong_vendor, std::uint32_t domain, int dof,
                    long long n) {
  std::error_code ec;
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const std::string v(dds::to_string(pong_vendor)), d = std::to_string(domain);
    ::execl(exe.c_str(), exe.c_str(), "bench-pong", "--dds", v.c_str(), "--domain", d.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  double us = -1;
  {
    auto part = dds::make_participant(ping_vendor, domain);
    auto w = part->make_writer<dds::PlantStateSample>(kPing);
    auto r = part->make_reader<dds::PlantStateSample>(kPong);
    dds::PlantStateSample s;
    s.run_id = "bench";
    s.x = s.x_dot = s.x_ddot = std::vector<double>(static_cast<size_t>(dof), 1.0);
    s.u = s.u_dot = s.energy_mode = std::vector<double>(15, 1.0);
    std::vector<dds::PlantStateSample> got;
    if (!w->wait_for_readers(1, 30s) || !r->wait_for_writers(1, 30s))
      throw std::runtime_error("bench ping-pong: no match in 30 s");
    // Warm-up until one echo comes back (a ping sent before the pong's reader matched us is
    // lost, so resend).
    bool echoed = false;
    const auto t_warm = Clock::now();
    while (!echoed) {
      s.step = -1;
      w->write(s);
      got.clear();
      if (r->take(got, 100ms) > 0) echoed = true;
      if (Clock::now() - t_warm > 30s) throw std::runtime_error("bench ping-pong: no echo");
    }
    const auto t0 = Clock::now();
    for (long long i = 0; i < n; ++i) {
      s.step = i;
      w->write(s);
      bool back = false;
      while (!back) {
        got.clear();
        if (r->take(got, 5s) == 0) throw std::runtime_error("bench ping-pong: echo lost");
        for (const auto& g : got) back = back || g.step == i;
      }
    }
    us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / n;
    s.step = -2;  // the pong exits
    w->write(s);
    w->wait_for_acknowledgments(1s);
  }
  int st = 0;
  const auto t_end = Clock::now();
  while (::waitpid(pid, &st, WNOHANG) == 0) {
    if (Clock::now() - t_end > 3s) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &st, 0);
      break;
    }
    ::usleep(10000);  // bounded reaping of the pong process, not synchronization
  }
  return us;
}

std::string self_exe() {
  std::error_code ec;
  return std::filesystem::read_symlink("/proc/self/exe", ec).string();
}

// min, median and max of `v` (and every value).
nlohmann::json spread(std::vector<double> v) {
  if (v.empty()) return {{"min", 0.0}, {"median", 0.0}, {"max", 0.0}, {"all", v}};
  nlohmann::json all = v;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  const double med = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return {{"min", v.front()}, {"median", med}, {"max", v.back()}, {"all", all}};
}

// Waits (bounded) for `pids`, killing what is left after `limit`; whether all exited 0.
bool reap(std::vector<pid_t>& pids, std::chrono::seconds limit) {
  bool ok = true;
  const auto t0 = Clock::now();
  while (!pids.empty()) {
    for (auto it = pids.begin(); it != pids.end();) {
      int st = 0;
      const pid_t r = ::waitpid(*it, &st, WNOHANG);
      if (r == *it) {
        ok = ok && WIFEXITED(st) && WEXITSTATUS(st) == 0;
        it = pids.erase(it);
      } else {
        ++it;
      }
    }
    if (pids.empty()) break;
    if (Clock::now() - t0 > limit) {
      for (pid_t p : pids) {
        ::kill(p, SIGKILL);
        ::waitpid(p, nullptr, 0);
      }
      pids.clear();
      return false;
    }
    ::usleep(20000);  // bounded reaping of the ring's processes, not synchronization
  }
  return ok;
}

// Starts a ring member: `exe` with `args`, every member on the chain's CPU with --pin-chain.
pid_t start_ring_member(const std::string& exe, std::vector<std::string> args,
                        const ChainAffinity& pin) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // A ring is a chain: with --pin-chain, every member on the chain's CPU.
    if (pin.enabled() && ::sched_setaffinity(0, sizeof pin.chain, &pin.chain) != 0) ::_exit(125);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// The members' reports in `dir` (I.json of member I): the spread of the laps (member 0's),
// each member's cost per lap and their CPU in all, into j.
void read_ring_members(nlohmann::json& j, const std::string& dir, int n) {
  nlohmann::json members = nlohmann::json::array();
  double cpu = 0;
  for (int i = 0; i < n; ++i) {
    std::ifstream f(dir + "/" + std::to_string(i) + ".json");
    nlohmann::json m;
    try {
      m = nlohmann::json::parse(f);
    } catch (const std::exception&) {
      j["failure"] = "ring member " + std::to_string(i) + " wrote no report";
      break;
    }
    const double nl = std::max(1.0, m["laps"].get<double>());
    if (i == 0) {
      std::vector<double> us = m["us_per_lap"].get<std::vector<double>>(), lps;
      for (double u : us) lps.push_back(u > 0 ? 1e6 / u : 0.0);
      j["us_per_lap"] = spread(us);
      j["laps_per_s"] = spread(lps);
    }
    cpu += m["cpu_us"].get<double>() / nl;
    members.push_back(
        {{"member", i},
         {"vendor", m["vendor"]},
         {"cpu_us_per_lap", m["cpu_us"].get<double>() / nl},
         {"switches_per_lap",
          (m["voluntary_switches"].get<double>() + m["involuntary_switches"].get<double>()) / nl},
         {"involuntary_per_lap", m["involuntary_switches"].get<double>() / nl},
         {"written_per_lap", m["written"].get<double>() / nl},
         {"taken_per_lap", m["taken"].get<double>() / nl}});
  }
  j["members"] = members;
  j["cpu_us_per_lap_all"] = cpu;
}

// A bare ring of vendors.size() scole-ring processes (member i on vendors[i]): laps per
// second and microseconds per lap over `repeats` timed segments of `laps` laps, and each
// member's cost per lap.
nlohmann::json ring_run(const std::vector<dds::Vendor>& vendors, int domain, int dof,
                        long long laps, int repeats, const ChainAffinity& pin) {
  const std::string exe = std::filesystem::path(self_exe()).parent_path().string() + "/scole-ring";
  if (::access(exe.c_str(), X_OK) != 0) return {{"failure", exe + " not found"}};
  const std::string dir = "/tmp/scole-bench-ring-" + std::to_string(::getpid());
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir, ec);
  const int n = static_cast<int>(vendors.size());
  std::vector<pid_t> pids;
  for (int i = 0; i < n; ++i)
    pids.push_back(start_ring_member(
        exe,
        {exe, "--index", std::to_string(i), "--size", std::to_string(n), "--vendor",
         std::string(dds::to_string(vendors[static_cast<size_t>(i)])), "--domain",
         std::to_string(domain), "--dof", std::to_string(dof), "--laps", std::to_string(laps),
         "--repeats", std::to_string(repeats), "--out", dir + "/" + std::to_string(i) + ".json"},
        pin));
  const bool ok = reap(pids, std::chrono::seconds(60 + laps * repeats / 500));
  nlohmann::json j{{"processes", n},
                   {"sample", "PlantState"},
                   {"doubles", 3 * dof + 45},
                   {"qos", "RELIABLE KEEP_ALL VOLATILE"},
                   {"hop", "listener on_data_available"}};
  std::string vs;
  for (auto v : vendors) vs += std::string(vs.empty() ? "" : ",") + std::string(dds::to_string(v));
  j["vendors"] = vs;
  read_ring_members(j, dir, n);
  if (!ok && !j.contains("failure")) j["failure"] = "a ring process failed or did not end";
  std::filesystem::remove_all(dir, ec);
  return j;
}

// A ring run's median microseconds a lap (ring_run), 0 when it gave none.
double ring_us(const nlohmann::json& ring) {
  return ring.contains("us_per_lap") ? ring["us_per_lap"]["median"].get<double>() : 0.0;
}

// The per-process cost table of one lockstep run from the files in `dir` (lockstep/cost.hpp).
nlohmann::json cost_table(const std::string& dir) {
  nlohmann::json rows = nlohmann::json::array();
  double cpu = 0, sw = 0, wr = 0, tk = 0;
  std::map<std::string, double> split_all;
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f);
    nlohmann::json c;
    try {
      c = nlohmann::json::parse(in);
    } catch (const std::exception&) {
      continue;
    }
    const double n = std::max(1.0, c["steps"].get<double>());
    const double s =
        (c["voluntary_switches"].get<double>() + c["involuntary_switches"].get<double>()) / n;
    // The CPU split: the main thread's compute, writes, takes and the rest (the runtime), and
    // the other threads (DDS's own). Older files have no split.
    nlohmann::json split;
    if (c.contains("main_thread_cpu_us")) {
      const double all = c["cpu_us"].get<double>(), main = c["main_thread_cpu_us"].get<double>();
      const double comp = c["compute_cpu_us"].get<double>(), w = c["write_cpu_us"].get<double>(),
                   t = c["take_cpu_us"].get<double>();
      split = {{"compute", comp / n},
               {"write", w / n},
               {"take", t / n},
               {"runtime", std::max(0.0, main - comp - w - t) / n},
               {"other_threads", std::max(0.0, all - main) / n}};
      for (const auto& [k, v] : split.items()) split_all[k] += v.get<double>();
    }
    rows.push_back({{"process", c["name"]},
                    {"cpu_us_per_step", c["cpu_us"].get<double>() / n},
                    {"cpu_split_us_per_step", split},
                    {"switches_per_step", s},
                    {"involuntary_per_step", c["involuntary_switches"].get<double>() / n},
                    {"written_per_step", c["written"].get<double>() / n},
                    {"taken_per_step", c["taken"].get<double>() / n},
                    {"take_calls_per_step", c["take_calls"].get<double>() / n},
                    {"peak_rss_kb", c["peak_rss_kb"]}});
    cpu += c["cpu_us"].get<double>() / n;
    sw += s;
    wr += c["written"].get<double>() / n;
    tk += c["taken"].get<double>() / n;
  }
  return {{"processes", rows},
          {"total",
           {{"cpu_us_per_step", cpu},
            {"switches_per_step", sw},
            {"written_per_step", wr},
            {"taken_per_step", tk},
            {"cpu_split_us_per_step", split_all}}}};
}

nlohmann::json lockstep_run(const std::string& scenario, const std::string& dds, int domain,
                            long long steps, const std::string& out_dir, int pin_chain,
                            const std::string& secure = "none") {
  Options o;
  o.pin_chain = pin_chain;
  o.secure = secure;
  o.scenario_path = scenario;
  o.steps = steps;
  o.dds = dds;
  o.domain = domain;
  o.out_dir = out_dir;
  o.record_dofs = false;
  return run_distributed(o);
}

}  // namespace

int bench_pong(dds::Vendor vendor, std::uint32_t domain) {
  dds::apply_config("loopback");
  auto part = dds::make_participant(vendor, domain);
  auto r = part->make_reader<dds::PlantStateSample>(kPing);
  auto w = part->make_writer<dds::PlantStateSample>(kPong);
  std::vector<dds::PlantStateSample> got;
  for (;;) {
    got.clear();
    if (r->take(got, 10s) == 0) return 1;
    for (const auto& g : got) {
      if (g.step == -2) return 0;
      w->write(g);
    }
  }
}

namespace {

const auto kC = dds::Vendor::Cyclone, kF = dds::Vendor::FastDds;

// The vendors of a ring of n per vendor combination (mixed: the lockstep's split, plant and
// sensors (and the orchestrator) on Cyclone, the rest on Fast DDS).
std::vector<dds::Vendor> ring_vendors(const std::string& v, int n) {
  std::vector<dds::Vendor> out;
  for (int i = 0; i < n; ++i) {
    if (v == "cyclone")
      out.push_back(kC);
    else if (v == "fastdds")
      out.push_back(kF);
    else
      out.push_back(i < n - 2 ? kC : kF);
  }
  return out;
}

// Whether every run's digest is the in-process one, and the runs' failures.
std::pair<bool, nlohmann::json> digests_and_failures(const std::vector<nlohmann::json>& runs,
                                                     const std::string& digest) {
  bool equal = true;
  nlohmann::json failures = nlohmann::json::array();
  for (const auto& x : runs) {
    equal = equal && x["digest"] == digest;
    if (!x["failure"].is_null()) failures.push_back(x["failure"]);
  }
  return {equal, failures};
}

// What the stages of one bench share: its configuration, the progress lines, the results the
// later stages compare with, and the JSON they fill.
struct Bench {
  Bench(const BenchConfig& config, const ChainAffinity& affinity, nlohmann::json& out)
      : c(config), pin(affinity), j(out) {}
  const BenchConfig& c;
  const ChainAffinity& pin;
  nlohmann::json& j;
  int dof = 0;
  std::string digest;      // of the in-process run
  std::string pin_option;  // for a `scole run` this bench starts as a command
  int stages = 0, stage = 0;
  nlohmann::json rt, rings, ls;  // the round trips, the rings, the lockstep runs
  std::string cost_dir = "/tmp/scole-bench-cost-" + std::to_string(::getpid());

  void say(const std::string& what) {
    if (c.progress) *c.progress << "[" << ++stage << "/" << stages << "] " << what << std::endl;
  }
  void done(const std::string& what) {
    if (c.progress) *c.progress << "      " << what << std::endl;
  }
  double ring_median(const std::string& v, int n) {
    if (!rings.contains(v) || !rings[v].contains(std::to_string(n))) return 0.0;
    return ring_us(rings[v][std::to_string(n)]);
  }
  // A lockstep run with the cost of a step per process (lockstep/cost.hpp); split: each
  // process's CPU split too.
  nlohmann::json cost_run(const std::string& scenario, const std::string& v, int domain,
                          const std::string& secure, bool split = false) {
    std::error_code ec;
    std::filesystem::remove_all(cost_dir, ec);
    std::filesystem::create_directories(cost_dir, ec);
    ::setenv("SCOLE_COST_DIR", cost_dir.c_str(), 1);
    if (split) ::setenv("SCOLE_COST_SPLIT", "1", 1);
    nlohmann::json r = lockstep_run(scenario, v, domain, c.steps, "", c.pin_chain, secure);
    ::unsetenv("SCOLE_COST_DIR");
    ::unsetenv("SCOLE_COST_SPLIT");
    r["cost"] = cost_table(cost_dir);
    std::filesystem::remove_all(cost_dir, ec);
    return r;
  }
  // The runs of one vendor combination: speeds, and the median run. One more run, not timed,
  // splits each process's CPU (lockstep/cost.hpp: the clock reads slow it by a few %): its
  // table goes with the median run's, as "cost_split".
  // `before`, if given, runs just before each timed run (the paired ring below).
  struct Repeated {
    nlohmann::json median, us, sps;
    std::vector<nlohmann::json> runs;
  };
  Repeated repeated(const std::string& scenario, const std::string& v, int domain,
                    const std::string& secure = "none", const std::function<void()>& before = {}) {
    std::vector<nlohmann::json> runs;
    std::vector<double> us;
    for (int i = 0; i < std::max(1, c.repeats); ++i) {
      if (before) before();
      runs.push_back(cost_run(scenario, v, domain, secure));
      const double sps = runs.back()["steps_per_s"].get<double>();
      us.push_back(sps > 0 ? 1e6 / sps : 0.0);
    }
    std::vector<size_t> order(runs.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return us[a] < us[b]; });
    std::vector<double> sps;
    for (double u : us) sps.push_back(u > 0 ? 1e6 / u : 0.0);
    nlohmann::json median = runs[order[order.size() / 2]];
    if (secure == "none") {
      const nlohmann::json s = cost_run(scenario, v, domain, secure, true);
      median["cost_split"] = s["cost"];
      median["cost_split"]["steps_per_s"] = s["steps_per_s"];
    }
    return {median, spread(us), spread(sps), runs};
  }
};

void inprocess_stage(Bench& b, const RunSetup& setup, const std::string& name) {
  const BenchConfig& c = b.c;
  b.say("in process, " + std::to_string(c.steps) + " steps of " + name);
  scole::RunOptions ro;
  const auto t0 = Clock::now();
  const nlohmann::json r = run_inprocess(setup, ro);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  b.j["inprocess"] = {
      {"steps_per_s", c.steps / s}, {"us_per_step", 1e6 * s / c.steps}, {"digest", r["digest"]}};
  b.done(std::to_string(static_cast<long long>(c.steps / s)) + " steps/s");
}

void roundtrip_stage(Bench& b) {
  const BenchConfig& c = b.c;
  struct Pair {
    const char* name;
    dds::Vendor a, b;
  };
  const Pair pairs[] = {{"cyclone", kC, kC}, {"fastdds", kF, kF}, {"mixed", kC, kF}};
  b.say("round trips of PlantState: cyclone, fastdds, mixed");
  for (const auto& p : pairs) {
    const double us = roundtrip_us(p.a, p.b, static_cast<uint32_t>(c.domain), b.dof, c.roundtrips);
    b.rt[p.name] = {{"roundtrip_us", us},          {"one_way_us", us / 2},
                    {"bound_us_per_step", 2 * us}, {"sample", "PlantState"},
                    {"doubles", 3 * b.dof + 45},   {"qos", "RELIABLE KEEP_ALL VOLATILE"}};
    b.done(std::string(p.name) + ": " + std::to_string(static_cast<int>(us)) + " us");
  }
  b.j["roundtrip"] = b.rt;
}

// The floor: bare rings of 4 and 5 processes per vendor combination.
void ring_stage(Bench& b) {
  const BenchConfig& c = b.c;
  b.say("bare rings of 4 and 5 processes: cyclone, fastdds, mixed");
  for (const char* v : {"cyclone", "fastdds", "mixed"}) {
    for (int n : {4, 5}) {
      const nlohmann::json r =
          ring_run(ring_vendors(v, n), c.domain, b.dof, c.ring_laps, c.repeats, b.pin);
      b.rings[v][std::to_string(n)] = r;
      b.done(std::string(v) + ", " + std::to_string(n) + " processes: " +
             (ring_us(r) > 0 ? std::to_string(static_cast<int>(ring_us(r))) + " us a lap (median)"
                             : r.value("failure", std::string("failed"))));
    }
  }
  b.j["ring"] = b.rings;
}

// A lockstep run's ratios to the rings of 4 and 5 measured first, and to the ring of 4 run
// just before each of its timed runs.
void ring_ratios(Bench& b, const std::string& v, double med, const nlohmann::json& us,
                 const std::vector<double>& paired_ring) {
  nlohmann::json& l = b.ls[v];
  for (int n : {4, 5}) {
    const double ring = b.ring_median(v, n);
    if (ring > 0) l["ratio_to_ring" + std::to_string(n)] = med / ring;
  }
  if (paired_ring.empty()) return;
  const std::vector<double> all_us = us["all"].get<std::vector<double>>();
  auto positive = [](const std::vector<double>& x) {
    return std::all_of(x.begin(), x.end(), [](double u) { return u > 0; });
  };
  if (paired_ring.size() == all_us.size() && positive(paired_ring) && positive(all_us)) {
    std::vector<double> ratios;
    for (size_t i = 0; i < all_us.size(); ++i) ratios.push_back(all_us[i] / paired_ring[i]);
    const nlohmann::json rs = spread(ratios);
    l["paired_ring4"] = {{"ring_us_per_lap", spread(paired_ring)}, {"ratio", rs}};
    l["ratio_to_ring4_paired"] = rs["median"];
  } else {
    l["paired_ring4"] = {{"failure", "a paired ring or lockstep run gave no time"}};
  }
}

// Lockstep over vendor combination v, `repeats` runs, with the cost of a step per process (of
// the run with the median speed).
void lockstep_vendor(Bench& b, const char* v, int domain) {
  const BenchConfig& c = b.c;
  b.say(std::string("lockstep over ") + v + ", " + std::to_string(c.repeats) + " x " +
        std::to_string(c.steps) + " steps");
  // The ring of 4 once more just before each timed lockstep run: a ratio of two runs a few
  // seconds apart, which the machine's drift over the minutes between the rings above and
  // this run does not move. The median of at least 3 segments, as above: a ring's first
  // timed segment is a few % slower than the next ones.
  std::vector<double> paired_ring;
  std::function<void()> ring_before;
  if (c.ring)
    ring_before = [&] {
      paired_ring.push_back(ring_us(ring_run(ring_vendors(v, 4), c.domain, b.dof, c.ring_laps,
                                             std::max(3, c.repeats), b.pin)));
    };
  const Bench::Repeated rep = b.repeated(c.scenario_path, v, domain, "none", ring_before);
  const nlohmann::json &r = rep.median, &us = rep.us, &sps_spread = rep.sps;
  const double bound = b.rt[v]["bound_us_per_step"].get<double>();
  // Each process's own peak since its exec (its cost file's VmHWM): the summary's figure is
  // wait4's ru_maxrss, which for a process smaller than the orchestrator at the fork is the
  // orchestrator's size then (this bench process's, here).
  nlohmann::json rss;
  for (const auto& p : r["cost"]["processes"])
    rss[p["process"].get<std::string>()] = p["peak_rss_kb"];
  const auto [equal, failures] = digests_and_failures(rep.runs, b.digest);
  const double med = us["median"].get<double>();
  b.ls[v] = {{"steps_per_s", sps_spread},
             {"us_per_step", us},
             {"processes", r["processes"].size()},
             {"bound_us_per_step", bound},
             {"ratio_to_bound", med > 0 ? med / bound : 0.0},
             {"digest_equal_inprocess", equal},
             {"failure", failures.empty() ? nlohmann::json() : failures},
             {"peak_rss_kb", rss},
             {"cost", r["cost"]},
             {"cost_split", r.value("cost_split", nlohmann::json())}};
  ring_ratios(b, v, med, us, paired_ring);
  b.done(std::to_string(static_cast<long long>(sps_spread["median"].get<double>())) +
         " steps/s (median; " +
         std::to_string(static_cast<long long>(sps_spread["min"].get<double>())) + " - " +
         std::to_string(static_cast<long long>(sps_spread["max"].get<double>())) + ")");
}

void lockstep_stage(Bench& b) {
  int d = b.c.domain + 1;
  for (const char* v : {"cyclone", "fastdds", "mixed"}) lockstep_vendor(b, v, d++);
  b.j["lockstep"] = b.ls;
}

// DDS Security (secure.hpp, sign) against the plain runs above, per vendor: the same
// lockstep runs, every message signed and every participant authenticated.
void secure_stage(Bench& b) {
  const BenchConfig& c = b.c;
  nlohmann::json sec;
  for (const char* v : {"cyclone", "fastdds"}) {
    b.say(std::string("lockstep over ") + v + " with --secure, " + std::to_string(c.repeats) +
          " x " + std::to_string(c.steps) + " steps");
    const Bench::Repeated rep = b.repeated(c.scenario_path, v, c.domain + 1, "sign");
    const auto [equal, failures] = digests_and_failures(rep.runs, b.digest);
    const double plain = b.ls[v]["steps_per_s"]["median"].get<double>();
    const double secured = rep.sps["median"].get<double>();
    sec[v] = {{"steps_per_s", rep.sps},
              {"plain_steps_per_s", plain},
              {"ratio_to_plain", plain > 0 ? secured / plain : 0.0},
              {"digest_equal_inprocess", equal},
              {"failure", failures.empty() ? nlohmann::json() : failures},
              {"cost", rep.median["cost"]}};
    b.done(std::to_string(static_cast<long long>(secured)) + " steps/s (median), " +
           std::to_string(plain > 0 ? secured / plain : 0.0) + " of plain");
  }
  b.j["secure"] = sec;
}

// Twelve per-node controller processes (UDC Eq. 64, one process per actuator).
void per_node_stage(Bench& b) {
  const BenchConfig& c = b.c;
  nlohmann::json& j = b.j;
  b.say("12 per-node controller processes, " + std::to_string(c.steps) + " steps");
  const std::string path = resolve_scenario("fig12_roll180_udc12_pernode");
  const Scenario sc12 = load_for_run(path, c.steps);
  const nlohmann::json ref = run_inprocess(make_setup(sc12), scole::RunOptions{});
  const Bench::Repeated rep = b.repeated(path, "cyclone", c.domain + 4);
  const nlohmann::json &r = rep.median, &us = rep.us, &sps_spread = rep.sps;
  const double sps = sps_spread["median"].get<double>();
  double cpu = 0, cpu_ctl = 0;
  int n_ctl = 0;
  for (const auto& p : r["processes"]) {
    cpu += p["cpu_s"].get<double>();
    if (p["component"].get<std::string>().rfind("udc.", 0) == 0) {
      cpu_ctl += p["cpu_s"].get<double>();
      ++n_ctl;
    }
  }
  bool equal = true;
  for (const auto& x : rep.runs) equal = equal && x["digest"] == ref["digest"];
  const int nproc = static_cast<int>(r["processes"].size());  // the orchestrator included
  j["per_node"] = {
      {"scenario", sc12.name},
      {"controller_processes", n_ctl},
      {"processes", nproc},
      {"steps_per_s", sps_spread},
      {"us_per_step", us},
      {"cpu_us_per_step_all_processes_whole_run", 1e6 * cpu / c.steps},
      {"cpu_us_per_step_per_controller_whole_run", n_ctl ? 1e6 * cpu_ctl / n_ctl / c.steps : 0.0},
      {"digest_equal_inprocess", equal},
      {"failure", r["failure"]},
      {"cost", r["cost"]},
      {"cost_split", r.value("cost_split", nlohmann::json())},
      {"target_steps_per_s", 2500}};
  if (c.ring) {
    const nlohmann::json ring = ring_run(std::vector<dds::Vendor>(static_cast<size_t>(nproc), kC),
                                         c.domain, b.dof, c.ring_laps, c.repeats, b.pin);
    j["ring"]["cyclone"][std::to_string(nproc)] = ring;
    if (ring_us(ring) > 0)
      j["per_node"]["ratio_to_ring" + std::to_string(nproc)] =
          us["median"].get<double>() / ring_us(ring);
    j["per_node"]["ring_processes"] = nproc;
  }
  b.done(std::to_string(static_cast<long long>(sps)) + " steps/s");
}

// The swap scenario with one more standby, started with the run and computing in shadow;
// the file's path.
std::string swap_bench_scenario(const std::string& dir) {
  std::ifstream in(resolve_scenario("swap_roll30_natural_to_udc"));
  std::stringstream text;
  text << in.rdbuf()
       << "\n[[controllers]]\nname = \"udc_shadow\"\ntype = \"udc_decentralized\"\nR = 0.01\n"
          "per_node = true\nshadow = true\n";
  const std::string scen = dir + "/swap_bench.toml";
  std::ofstream(scen) << text.str();
  return scen;
}

// A swap's outcome as the bench reports it, its times in ms (-1: none).
double ms_of(const nlohmann::json& x, const char* key) {
  return x.contains(key) ? 1e3 * x[key].get<double>() : -1.0;
}
nlohmann::json swap_outcome(const nlohmann::json& a) {
  return {{"state", a["state"]},
          {"step", a["step"]},
          {"scheduled_ms", ms_of(a, "scheduled_after_s")},
          {"takeover_ms", ms_of(a, "done_after_s")},
          {"reason", a["reason"]}};
}

// Live swap latency: `scole run` of the swap scenario as a child, with one more standby
// started with the run (in shadow); swap to it (running), then to the per-node UDC standby
// (started on request). Latency: from the request to the reply that the new controller's
// command was applied at the takeover step.
void swap_stage(Bench& b) {
  const BenchConfig& c = b.c;
  b.say("live swap latency");
  std::error_code ec;
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  const std::string dir = "/tmp/scole-bench-swap-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir, ec);
  const std::string scen = swap_bench_scenario(dir);
  const std::string run_id = "bench-swap-" + std::to_string(::getpid());
  const long long steps = std::max<long long>(c.steps, 20000);
  const std::string cmd = "'" + exe + "' run '" + scen + "' --steps " + std::to_string(steps) +
                          " --domain " + std::to_string(c.domain + 5) + " --run-id " + run_id +
                          b.pin_option + " --no-dofs --no-plots --out '" + dir + "/out' > '" + dir +
                          "/log' 2>&1";
  std::thread child([&]() { (void)std::system(cmd.c_str()); });
  const std::string reg = registry_dir() + "/" + run_id + ".json";
  const auto t0 = Clock::now();
  while (!std::filesystem::exists(reg) && Clock::now() - t0 < 60s)
    ::usleep(20000);  // polling a file
  nlohmann::json sw;
  // A request that cannot be made (the run never came up, or ended) is a result of the stage,
  // not the end of the bench: the thread running the child is joined all the same.
  auto ask = [&](const std::string& to) -> nlohmann::json {
    SwapRequestOptions q;
    q.run_id = run_id;
    q.to = to;
    q.timeout_s = 60;
    try {
      return request_swap(q);
    } catch (const std::exception& e) {
      return {{"state", "error"}, {"step", -1}, {"reason", e.what()}};
    }
  };
  // Let the shadow standby come up (the run goes on meanwhile).
  const nlohmann::json a = ask("udc_shadow");
  const nlohmann::json bb = ask("udc_nodes");
  sw["to_running_standby"] = swap_outcome(a);
  sw["to_standby_started_on_request"] = swap_outcome(bb);
  sw["target_ms"] = 100;
  child.join();
  std::ifstream f(dir + "/out/summary.json");
  try {
    const nlohmann::json r = nlohmann::json::parse(f);
    sw["run_failure"] = r["failure"];
    sw["swaps"] = r["swaps"];
    sw["steps_per_s"] = r["steps_per_s"];
  } catch (const std::exception& e) {
    sw["run_failure"] = std::string("no summary: ") + e.what();
  }
  std::filesystem::remove_all(dir, ec);
  b.j["swap_latency"] = sw;
  b.done("to a running standby " + std::to_string(ms_of(a, "done_after_s")) +
         " ms, to one started on request " + std::to_string(ms_of(bb, "done_after_s")) + " ms");
}

// A `scole run` process of its own of `steps` steps into `out`: its summary, with each
// process's peak RSS since its exec, from its cost file (VmHWM). The summary's is wait4's
// ru_maxrss, kept across exec, so a process smaller than its parent at the fork (this bench
// process, the orchestrator) would report the parent's size in both runs and hide its own
// growth.
nlohmann::json memory_run(const Bench& b, long long steps, int domain, const std::string& out) {
  std::error_code ec;
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  const std::string costs = out + "-cost";
  std::filesystem::create_directories(costs, ec);
  const std::string cmd = "SCOLE_COST_DIR='" + costs + "' '" + exe + "' run '" + b.c.scenario_path +
                          "' --steps " + std::to_string(steps) + " --domain " +
                          std::to_string(domain) + b.pin_option + " --no-dofs --out '" + out +
                          "' > /dev/null";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("bench: failed: " + cmd);
  std::ifstream f(out + "/summary.json");
  nlohmann::json run = nlohmann::json::parse(f);
  run["peak_rss_kb"] = nlohmann::json::object();
  const nlohmann::json table = cost_table(costs);
  for (const auto& p : table["processes"])
    run["peak_rss_kb"][p["process"].get<std::string>()] = p["peak_rss_kb"];
  return run;
}

// Streaming: a 100,000-step run needs no more memory than a 1,000-step one (within 10 %).
void memory_stage(Bench& b) {
  const BenchConfig& c = b.c;
  b.say("memory: 1,000 and 100,000 steps, peak RSS");
  const std::string dir = "/tmp/scole-bench-" + std::to_string(::getpid());
  std::error_code ec;
  const nlohmann::json small = memory_run(b, 1000, c.domain + 1, dir + "/small");
  const nlohmann::json big = memory_run(b, 100000, c.domain + 2, dir + "/big");
  std::filesystem::remove_all(dir, ec);
  nlohmann::json m;
  bool ok = small["failure"].is_null() && big["failure"].is_null();
  std::vector<std::string> processes{"orchestrator"};
  for (const auto& k : component_names()) processes.push_back(k);
  for (const std::string& comp : processes) {
    const long a = small["peak_rss_kb"].value(comp, 0L), bg = big["peak_rss_kb"].value(comp, 0L);
    m[comp] = {{"peak_rss_kb_1000", a},
               {"peak_rss_kb_100000", bg},
               {"ratio", a > 0 ? static_cast<double>(bg) / a : 0.0}};
    if (a <= 0 || bg > 1.1 * a) ok = false;
  }
  m["within_10_percent"] = ok;
  m["steps_per_s_100000"] = big["steps_per_s"];
  b.j["memory"] = m;
  b.done(ok ? "within 10 %" : "not within 10 %");
}

}  // namespace

nlohmann::json bench(const BenchConfig& c) {
  const ChainAffinity pin = chain_affinity(c.pin_chain);  // refused before anything runs
  dds::apply_config("loopback");
  const Scenario sc = load_for_run(c.scenario_path, c.steps);
  const RunSetup setup = make_setup(sc);
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["steps"] = c.steps;
  j["machine_cores"] = ::sysconf(_SC_NPROCESSORS_ONLN);
  j["pin_chain"] = pin.enabled() ? nlohmann::json(pin.cpu) : nlohmann::json();
  Bench b{c, pin, j};
  b.pin_option = pin.enabled() ? " --pin-chain " + std::to_string(pin.cpu) : "";
  b.stages = 5 + c.ring + c.per_node + c.swap + c.memory +
             2 * c.secure;  // in process, round trips, 3 vendors

  if (c.progress && pin.enabled())
    *c.progress << "bench: --pin-chain " << pin.cpu << ": every ring member and the chain of every "
                << "lockstep run on CPU " << pin.cpu << ", the orchestrator and maneuver on "
                << cpu_list(pin.rest) << std::endl;
  inprocess_stage(b, setup, sc.name);
  b.digest = j["inprocess"]["digest"].get<std::string>();
  b.dof = setup.fe.dof();
  roundtrip_stage(b);
  if (c.ring) ring_stage(b);
  lockstep_stage(b);
  if (c.secure) secure_stage(b);
  // The goals the verdicts (scole bench's last table) are judged against.
  j["targets"] = {{"cyclone_steps_per_s", 6000},     {"cyclone_ratio_to_ring4", 1.5},
                  {"fastdds_ratio_to_ring4", 2.0},   {"mixed_ratio_to_ring4", 2.0},
                  {"per_node_12_steps_per_s", 2500}, {"per_node_ratio_to_ring17", 1.5},
                  {"swap_latency_ms", 100}};
  if (c.per_node) per_node_stage(b);
  if (c.swap) swap_stage(b);
  if (c.memory) memory_stage(b);
  return j;
}

}  // namespace scole::distributed
