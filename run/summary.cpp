#include "run/summary.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <vector>

namespace scole::distributed {

namespace {

// The laws of the controllers the scenario starts with, as they named them when ready.
std::string controller_names(const SummaryInputs& in) {
  std::string names;
  const auto& laws = in.status.law_names();
  for (const auto& m : in.members.list) {
    if (!m.controller || !in.sc.controllers[static_cast<size_t>(m.inst.def)].active) continue;
    auto law = laws.find(m.name);
    if (law == laws.end()) continue;
    const std::string n = law->second + (m.inst.per_node ? " per node" : "");
    if (names.find(n) == std::string::npos) names += (names.empty() ? "" : "; ") + n;
  }
  return names;
}

nlohmann::json processes(const SummaryInputs& in) {
  rusage self{};
  ::getrusage(RUSAGE_SELF, &self);
  nlohmann::json procs = nlohmann::json::array();
  procs.push_back({{"component", "orchestrator"},
                   {"pid", ::getpid()},
                   {"vendor", dds::to_string(in.vendors.at("orchestrator"))},
                   {"peak_rss_kb", self.ru_maxrss},
                   {"cpu_s", self.ru_utime.tv_sec + self.ru_stime.tv_sec +
                                 1e-6 * (self.ru_utime.tv_usec + self.ru_stime.tv_usec)}});
  std::vector<Child> all = in.members.finished;
  for (const auto& m : in.members.list)
    if (!m.gone && !m.joined) all.push_back(m.child);
  for (const auto& c : all) {
    procs.push_back({{"component", c.name},
                     {"pid", c.pid},
                     {"vendor", dds::to_string(c.vendor)},
                     {"peak_rss_kb", c.peak_rss_kb},
                     {"cpu_s", c.cpu_s},
                     {"exit", WIFEXITED(c.status) ? WEXITSTATUS(c.status) : -WTERMSIG(c.status)}});
    if (!c.cpus.empty()) procs.back()["cpus"] = c.cpus;  // --pin-chain
  }
  return procs;
}

}  // namespace

nlohmann::json summary_extra(const SummaryInputs& in) {
  long long rejected = 0;
  for (const auto& [name, s] : in.status.all()) rejected += s.rejected;
  nlohmann::json extra;
  extra["plant"] = {{"order", in.sc.plant.order == PlantOrder::Full ? "full" : "quasi_modal"},
                    {"modes", in.sc.plant.modes},
                    {"design_modes", in.sc.design_modes_or_plant()}};
  extra["controller"] = controller_names(in);
  extra["transport"] = in.transport;
  extra["rejected"] = rejected;
  extra["run_id"] = in.run_id;
  extra["dds_domain"] = in.domain;
  extra["lockstep_s"] = in.lockstep_s;
  extra["steps_per_s"] = in.lockstep_s > 0 && in.recorded > 0 ? in.recorded / in.lockstep_s : 0.0;
  extra["grant_window"] = in.grant_window;
  extra["swaps"] = swaps_json(in.roster.swaps());
  extra["swaps_refused"] = in.swaps_refused;
  extra["controller_faults"] = in.controller_faults;
  extra["shadow_rows"] = in.shadow_rows;
  // What the nodes refused (their last Status) and what the orchestrator's readers refused.
  std::map<std::string, long long> by;
  for (const auto& [name, s] : in.status.all())
    for (std::size_t i = 0; i < s.refused_from.size() && i < s.refused_count.size(); ++i)
      by[s.refused_from[i]] += s.refused_count[i];
  if (in.ids)
    for (const auto& [from, n] : in.ids->rejected_by()) by[from.hex()] += n;
  extra["refused_by"] = by.empty() ? nlohmann::json::object() : nlohmann::json(by);
  extra["processes"] = processes(in);
  return extra;
}

}  // namespace scole::distributed
