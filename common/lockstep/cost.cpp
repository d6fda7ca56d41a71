#include "common/lockstep/cost.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/dds/transport.hpp"

namespace scole::lockstep::cost {

namespace {
struct Mark {
  bool set = false;
  double cpu_us = 0, main_cpu_us = 0, compute_us = 0;
  long voluntary = 0, involuntary = 0;
  dds::IoCounts io;
};
Mark g_begin, g_end;
std::atomic<bool> g_on{false};
std::atomic<long long> g_compute_ns{0};

// The process's peak resident set since its exec (VmHWM, in kB; the mm is new at exec). Not
// getrusage's ru_maxrss: that is kept across exec, so a process forked by a large one reports
// its parent's size at the fork. -1 when /proc cannot tell.
long peak_rss_kb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  return -1;
}

Mark now() {
  rusage r{};
  ::getrusage(RUSAGE_SELF, &r);
  Mark m;
  m.set = true;
  m.cpu_us = 1e6 * static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
             static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
  m.voluntary = r.ru_nvcsw;
  m.involuntary = r.ru_nivcsw;
  m.io = dds::io_counts();
  m.main_cpu_us = dds::thread_cpu_us();
  m.compute_us = 1e-3 * static_cast<double>(g_compute_ns.load(std::memory_order_relaxed));
  return m;
}
}  // namespace

void begin() {
  const char* dir = std::getenv("SCOLE_COST_DIR");
  const char* split = std::getenv("SCOLE_COST_SPLIT");
  const bool on = dir != nullptr && dir[0] != '\0' && split != nullptr && std::string(split) == "1";
  g_on.store(on, std::memory_order_relaxed);
  dds::time_io(on);
  g_begin = now();
  g_end = Mark{};
}

// The writes and takes made inside (a node writes its outputs in its compute) are not
// counted twice: they go to write and take.
Compute::Compute() {
  if (!g_on.load(std::memory_order_relaxed)) return;
  const dds::IoCounts io = dds::io_counts();
  io0_ = io.write_cpu_us + io.take_cpu_us;
  t0_ = dds::thread_cpu_us();
}
Compute::~Compute() {
  if (t0_ < 0) return;
  const double t = dds::thread_cpu_us();
  const dds::IoCounts io = dds::io_counts();
  const double us = (t - t0_) - (io.write_cpu_us + io.take_cpu_us - io0_);
  g_compute_ns.fetch_add(static_cast<long long>(1e3 * us), std::memory_order_relaxed);
}

void end() {
  if (g_begin.set && !g_end.set) g_end = now();
}

void write(const std::string& name, const std::string& component, long long steps) {
  const char* dir = std::getenv("SCOLE_COST_DIR");
  if (dir == nullptr || dir[0] == '\0' || !g_begin.set) return;
  end();
  nlohmann::json j{{"name", name},
                   {"component", component},
                   {"pid", ::getpid()},
                   {"steps", steps},
                   {"cpu_us", g_end.cpu_us - g_begin.cpu_us},
                   {"voluntary_switches", g_end.voluntary - g_begin.voluntary},
                   {"involuntary_switches", g_end.involuntary - g_begin.involuntary},
                   {"written", g_end.io.written - g_begin.io.written},
                   {"taken", g_end.io.taken - g_begin.io.taken},
                   {"take_calls", g_end.io.take_calls - g_begin.io.take_calls},
                   {"peak_rss_kb", peak_rss_kb()}};
  if (g_on.load(std::memory_order_relaxed)) {
    j["main_thread_cpu_us"] = g_end.main_cpu_us - g_begin.main_cpu_us;
    j["compute_cpu_us"] = g_end.compute_us - g_begin.compute_us;
    j["write_cpu_us"] = g_end.io.write_cpu_us - g_begin.io.write_cpu_us;
    j["take_cpu_us"] = g_end.io.take_cpu_us - g_begin.io.take_cpu_us;
  }
  std::ofstream(std::string(dir) + "/" + name + "-" + std::to_string(::getpid()) + ".json")
      << j.dump() << "\n";
}

}  // namespace scole::lockstep::cost
