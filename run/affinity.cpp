#include "run/affinity.hpp"

#include <dirent.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace scole::distributed {

ChainAffinity chain_affinity(int cpu) {
  ChainAffinity a;
  if (cpu == -1) return a;
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (::sched_getaffinity(0, sizeof allowed, &allowed) != 0)
    throw std::runtime_error(std::string("sched_getaffinity: ") + std::strerror(errno));
  const std::string opt = "--pin-chain " + std::to_string(cpu) + ": ";
  if (cpu < 0 || cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &allowed))
    throw std::invalid_argument(opt + "not a CPU this process may use (" + cpu_list(allowed) + ")");
  if (CPU_COUNT(&allowed) < 2)
    throw std::invalid_argument(opt + "this process may use CPU " + cpu_list(allowed) +
                                " only; the work off the chain needs another");
  a.cpu = cpu;
  CPU_ZERO(&a.chain);
  CPU_SET(cpu, &a.chain);
  a.all = allowed;
  a.rest = allowed;
  CPU_CLR(cpu, &a.rest);
  return a;
}

void bind_process(const cpu_set_t& set) {
  DIR* d = ::opendir("/proc/self/task");
  if (d == nullptr)
    throw std::runtime_error(std::string("/proc/self/task: ") + std::strerror(errno));
  std::string refused;
  while (const dirent* e = ::readdir(d)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    const pid_t tid = static_cast<pid_t>(std::stol(e->d_name));
    // A thread that ended since the listing is no error.
    if (::sched_setaffinity(tid, sizeof set, &set) != 0 && errno != ESRCH && refused.empty())
      refused = std::string("thread ") + e->d_name + ": " + std::strerror(errno);
  }
  ::closedir(d);
  if (!refused.empty())
    throw std::runtime_error("cannot bind to CPU " + cpu_list(set) + ": " + refused);
}

ProcessBinding::ProcessBinding(const ChainAffinity& a) : a_(a) {
  if (a_.enabled()) bind_process(a_.rest);
}

ProcessBinding::~ProcessBinding() {
  if (!a_.enabled()) return;
  try {
    bind_process(a_.all);
  } catch (const std::exception&) {
    // A destructor does not throw; the threads keep the rest's CPUs.
  }
}

std::string cpu_list(const cpu_set_t& set) {
  std::string out;
  for (int i = 0; i < CPU_SETSIZE; ++i) {
    if (!CPU_ISSET(i, &set)) continue;
    int j = i;
    while (j + 1 < CPU_SETSIZE && CPU_ISSET(j + 1, &set)) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(i);
    if (j > i) out += "-" + std::to_string(j);
    i = j;
  }
  return out;
}

}  // namespace scole::distributed
