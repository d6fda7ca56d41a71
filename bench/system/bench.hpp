// `scole bench`: lockstep steps per second over each vendor combination, in-process steps per
// second, a ping-pong round trip of the largest per-step sample (PlantState, same QoS) with
// the bound it implies (four one-way latencies per step), peak RSS of every process, and the
// memory streaming check (1,000 vs 100,000 steps); steps per second with 12 per-node
// controller processes, and the latency of a live swap from the request to the takeover (to a
// standby already computing in shadow, and to one started on request).
// The transport's floor beside them, in the same run: bare rings of 4 and 5 `scole-ring`
// processes (17 beside the per-node figure) passing the same sample with the same QoS, one
// listener callback a hop, and each lockstep figure's ratio to them; the spread (min, median,
// max) of several repeats; and per process of each lockstep run the cost of a step: CPU time,
// context switches, samples written and taken (lockstep/cost.hpp). DDS Security against
// plain: the Cyclone and Fast DDS lockstep runs again with --secure, and their ratio.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "common/dds/transport.hpp"

namespace scole::distributed {

struct BenchConfig {
  std::string scenario_path;
  long long steps = 2000;
  long long roundtrips = 2000;
  bool memory = true;
  int domain = 220;            // domains domain .. domain + 5 are used
  bool per_node = true;        // 12 per-node controller processes (fig12_roll180_udc12_pernode)
  bool swap = true;            // live swap latency (swap_roll30_natural_to_udc)
  bool ring = true;            // the bare DDS rings of 4, 5 (and 17) scole-ring processes
  bool secure = true;          // the Cyclone and Fast DDS lockstep runs again with DDS Security
  int repeats = 3;             // lockstep runs per vendor combination; timed segments of each ring
  long long ring_laps = 2000;  // laps per timed ring segment
  int pin_chain = -1;  // --pin-chain CPU of every lockstep run (affinity.hpp), the ring members
                       // on that CPU too; -1: none
  std::ostream* progress = nullptr;  // one line per stage and its result, when given
};

nlohmann::json bench(const BenchConfig& c);

// The pong side of the round trip, as `scole bench-pong` (a process of its own).
int bench_pong(dds::Vendor vendor, std::uint32_t domain);

}  // namespace scole::distributed
