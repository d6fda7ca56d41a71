// Joins a run's DDS domain and writes 12 bad samples its components must reject: a
// measurement, a command and a maneuver command each from another run, with a NaN, of the
// wrong length, and for a step already done. It makes no endpoint of the chain's topics
// before every component of the run is Ready (so it never counts among the peers a component
// waits for: an outside reader of PlantState could stand in for the sensors in the plant's
// match count, and the first PlantState would be lost to them). Then it writes them, once its
// writers are matched and the run has gone on for 50 more steps, aimed at a step in flight,
// and exits 0 once the components' Status reports count 12 rejected samples (1 on timeout, 2
// on bad arguments).
//
//   in   scole/plant_state       PlantState        when to write
//   in   scole/status            Status            the rejected counts
//   out  scole/measurement       Measurement       4 bad ones
//   out  scole/command           Command           4 bad ones
//   out  scole/maneuver_command  ManeuverCommand   4 bad ones
//
// usage: scole_bad_samples SCENARIO_PATH DOMAIN RUN_ID [TIMEOUT_S]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "common/dds/config.hpp"
#include "common/dds/transport.hpp"
#include "common/lockstep/lockstep.hpp"
#include "nodes/actuators/actuator_samples.hpp"
#include "nodes/plant/plant_samples.hpp"
#include "nodes/topics.hpp"
#include "record/record.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace dds = scole::dds;
namespace lockstep = scole::lockstep;

template <class W, class S>
void write_bad(W& w, const S& good, size_t n) {
  S s = good;  // from another run
  s.run_id = "another-run";
  w.write(s);
  s = good;  // NaN
  if (n) s.values[0] = std::nan("");
  w.write(s);
  s = good;  // wrong length
  s.values.push_back(0.0);
  w.write(s);
  s = good;  // a step already done
  s.step = 0;
  w.write(s);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s SCENARIO_PATH DOMAIN RUN_ID [TIMEOUT_S]\n", argv[0]);
    return 2;
  }
  const std::string run_id = argv[3];
  const auto limit = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(argc > 4 ? std::atof(argv[4]) : 60.0));
  const auto end = Clock::now() + limit;
  const scole::Scenario sc = scole::load_for_run(argv[1], -1);
  const scole::RunSetup setup = scole::make_setup(sc);
  const size_t ns = setup.sensors.size(), p = setup.actuators.size();

  dds::apply_config("loopback");
  auto part =
      dds::make_participant(dds::Vendor::Cyclone, static_cast<std::uint32_t>(std::atoi(argv[2])));
  auto r_status = part->make_reader<dds::StatusSample>(lockstep::kTopicStatus, {true});

  // Every component Ready (Status is durable: the latest of each is there for a late reader).
  std::map<std::string, long long> rejected;
  std::map<std::string, bool> ready;
  std::vector<dds::StatusSample> buf;
  auto read_status = [&] {
    buf.clear();
    r_status->take(buf, 100ms);
    for (const auto& s : buf)
      if (s.run_id == run_id) {
        rejected[s.component] = s.rejected;
        if (s.ready) ready[s.component] = true;
      }
  };
  const char* const members[] = {"plant", "sensors", "maneuver", "actuators", "controller"};
  auto all_ready = [&] {
    for (const char* m : members)
      if (!ready.count(m)) return false;
    return true;
  };
  while (!all_ready() && Clock::now() < end) read_status();
  if (!all_ready()) {
    std::fprintf(stderr, "run %s: its components did not all become ready\n", run_id.c_str());
    return 1;
  }
  auto r_state = part->make_reader<dds::PlantStateSample>(scole::kTopicPlantState);
  auto w_meas = part->make_writer<dds::MeasurementSample>(scole::kTopicMeasurement, {true});
  auto w_cmd = part->make_writer<dds::CommandSample>(scole::kTopicCommand, {true});
  auto w_man = part->make_writer<dds::ManeuverCommandSample>(scole::kTopicManeuverCommand);
  const auto left = end - Clock::now();
  if (!(w_meas->wait_for_readers(1, left) && w_cmd->wait_for_readers(1, left) &&
        w_man->wait_for_readers(1, left))) {
    std::fprintf(stderr, "no component reads the bad samples\n");
    return 1;
  }
  // The writer side has matched; 50 steps later the readers' side has too.
  long long first = -1, seen = -1;
  std::vector<dds::PlantStateSample> sbuf;
  while ((first < 0 || seen < first + 50) && Clock::now() < end) {
    sbuf.clear();
    r_state->take(sbuf, 100ms);
    for (const auto& s : sbuf)
      if (s.run_id == run_id) {
        seen = std::max<long long>(seen, s.step);
        if (first < 0) first = s.step;
      }
  }
  r_state.reset();  // a reader that no longer takes must not hold the plant's writer back
  if (first < 0 || seen < first + 50) {
    std::fprintf(stderr, "run %s did not step on\n", run_id.c_str());
    return 1;
  }
  const long long f = seen + 3;
  write_bad(*w_meas, dds::MeasurementSample{run_id, f, std::vector<double>(ns, 0.0)}, ns);
  write_bad(*w_cmd, dds::CommandSample{run_id, "intruder", f, std::vector<double>(p, 0.0)}, p);
  write_bad(*w_man, dds::ManeuverCommandSample{run_id, f, std::vector<double>(p, 0.0)}, p);

  long long total = 0;
  while (total < 12 && Clock::now() < end) {
    read_status();
    total = 0;
    for (const auto& [c, n] : rejected) total += n;
  }
  std::printf("rejected %lld\n", total);
  return total == 12 ? 0 : 1;
}
