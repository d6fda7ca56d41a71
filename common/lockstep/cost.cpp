#include "lockstep/cost.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "dds/transport.hpp"

namespace scole::lockstep::cost {

namespace {
struct Mark {
  bool set = false;
  double cpu_us = 0;
  long voluntary = 0, involuntary = 0;
  dds::IoCounts io;
};
Mark g_begin, g_end;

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
  return m;
}
}  // namespace

void begin() {
  g_begin = now();
  g_end = Mark{};
}

void end() {
  if (g_begin.set && !g_end.set) g_end = now();
}

void write(const std::string& name, const std::string& component, long long steps) {
  const char* dir = std::getenv("SCOLE_COST_DIR");
  if (dir == nullptr || dir[0] == '\0' || !g_begin.set) return;
  end();
  rusage r{};
  ::getrusage(RUSAGE_SELF, &r);
  const nlohmann::json j{{"name", name},
                         {"component", component},
                         {"pid", ::getpid()},
                         {"steps", steps},
                         {"cpu_us", g_end.cpu_us - g_begin.cpu_us},
                         {"voluntary_switches", g_end.voluntary - g_begin.voluntary},
                         {"involuntary_switches", g_end.involuntary - g_begin.involuntary},
                         {"written", g_end.io.written - g_begin.io.written},
                         {"taken", g_end.io.taken - g_begin.io.taken},
                         {"take_calls", g_end.io.take_calls - g_begin.io.take_calls},
                         {"peak_rss_kb", r.ru_maxrss}};
  std::ofstream(std::string(dir) + "/" + name + "-" + std::to_string(::getpid()) + ".json")
      << j.dump() << "\n";
}

}  // namespace scole::lockstep::cost
