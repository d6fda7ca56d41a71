// `scole bench`: lockstep steps per second over each vendor combination, in-process steps per
// second, a ping-pong round trip of the largest per-step sample (PlantState, same QoS) with
// the bound it implies (four one-way latencies per step), peak RSS of every process, and the
// memory streaming check (1,000 vs 100,000 steps); steps per second with 12 per-node
// controller processes, and the latency of a live swap from the request to the takeover (to a
// standby already computing in shadow, and to one started on request).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "dds/transport.hpp"

namespace scole::distributed {

struct BenchConfig {
  std::string scenario_path;
  long long steps = 2000;
  long long roundtrips = 2000;
  bool memory = true;
  int domain = 220;  // domains domain .. domain + 5 are used
  bool per_node = true;  // 12 per-node controller processes (fig12_roll180_udc12_pernode)
  bool swap = true;      // live swap latency (swap_roll30_natural_to_udc)
  std::ostream* progress = nullptr;  // one line per stage and its result, when given
};

nlohmann::json bench(const BenchConfig& c);

// The pong side of the round trip, as `scole bench-pong` (a process of its own).
int bench_pong(dds::Vendor vendor, std::uint32_t domain);

}  // namespace scole::distributed
