// Joins a run's DDS domain and writes 12 bad samples its components must reject: a
// measurement, a command and a maneuver command each from another run, with a NaN, of the
// wrong length, and for a step already done. It writes them once PlantState(5) of the run is
// out, aimed at a step in flight, and exits 0 once the components' Status reports count 12
// rejected samples (1 on timeout, 2 on bad arguments).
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

#include "record.hpp"
#include "dds/config.hpp"
#include "dds/transport.hpp"
#include "lockstep/lockstep.hpp"
#include "actuators/actuator_samples.hpp"
#include "plant/plant_samples.hpp"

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
  auto r_state = part->make_reader<dds::PlantStateSample>(lockstep::kTopicPlantState);
  auto r_status = part->make_reader<dds::StatusSample>(lockstep::kTopicStatus, {true});
  auto w_meas = part->make_writer<dds::MeasurementSample>(lockstep::kTopicMeasurement, {true});
  auto w_cmd = part->make_writer<dds::CommandSample>(lockstep::kTopicCommand, {true});
  auto w_man = part->make_writer<dds::ManeuverCommandSample>(lockstep::kTopicManeuverCommand);

  // PlantState(5) of the run: the chain is stepping, step 0 is done everywhere.
  long long seen = -1;
  std::vector<dds::PlantStateSample> sbuf;
  while (seen < 5 && Clock::now() < end) {
    sbuf.clear();
    r_state->take(sbuf, 100ms);
    for (const auto& s : sbuf)
      if (s.run_id == run_id) seen = std::max<long long>(seen, s.step);
  }
  if (seen < 5) {
    std::fprintf(stderr, "run %s did not step\n", run_id.c_str());
    return 1;
  }
  const long long f = seen + 3;
  const auto left = end - Clock::now();
  if (!(w_meas->wait_for_readers(1, left) && w_cmd->wait_for_readers(1, left) &&
        w_man->wait_for_readers(1, left))) {
    std::fprintf(stderr, "no component reads the bad samples\n");
    return 1;
  }
  write_bad(*w_meas, dds::MeasurementSample{run_id, f, std::vector<double>(ns, 0.0)}, ns);
  write_bad(*w_cmd, dds::CommandSample{run_id, "intruder", f, std::vector<double>(p, 0.0)}, p);
  write_bad(*w_man, dds::ManeuverCommandSample{run_id, f, std::vector<double>(p, 0.0)}, p);

  std::map<std::string, long long> rejected;
  std::vector<dds::StatusSample> buf;
  long long total = 0;
  while (total < 12 && Clock::now() < end) {
    buf.clear();
    r_status->take(buf, 100ms);
    for (const auto& s : buf)
      if (s.run_id == run_id) rejected[s.component] = s.rejected;
    total = 0;
    for (const auto& [c, n] : rejected) total += n;
  }
  std::printf("rejected %lld\n", total);
  return total == 12 ? 0 : 1;
}
