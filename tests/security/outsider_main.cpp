// scole-outsider: a participant that is no member of a run, for the security tests. It finds
// the run by its registry entry (as `--join` does), then:
//   --forge    copies every Command and ActuatorForce it sees, with the same run id, lengths
//              and finite values, changed (x 1000 + 1), for that step and for every step up to
//              the end of the run, and writes the copies as fast as it can; and for every
//              PlantState it sees, record batches of the 128 states after it, their
//              displacements changed so (the recorder's digest would show one taken);
//   --listen   a RELIABLE KEEP_ALL reader of every data topic that takes what arrives;
//              with --stop-after N it stops itself (SIGSTOP) once it has taken N samples, with
//              --die-after N it kills itself (SIGKILL): the outside reader, stopped or dead
//              mid-run, that a run must not wait for.
//   --early    --domain D --dds V: on the run's domain before the run starts, a writer and a
//              reader of every data topic (each counts as a match of the members' endpoints
//              unless they count members only) and, durable, a design model forged for the run
//              (the controllers must take only the plant's); it waits for the run to register
//              and to end.
//   --blind    writes a Command (controller "udc10") and an ActuatorForce for every step of the
//              run, 10 values each, without having seen any (what an outsider that sees nothing
//              can still try), once its writers matched a reader of the run or after 1 s,
//              then forges what it sees as --forge does.
// With --identity DIR it joins under the DDS Security files of DIR (a member's folder of a
// secured run, or one made for the test; --identity-of NAME: the run's own folder of member
// NAME); without, it has none (unauthenticated). An endpoint
// the run's access control refuses is listed in "refused" (its creation failed).
// It ends when the run's registry entry is gone (the run is over) or after --timeout-s.
// Prints what it did as one JSON line on stdout.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/config.hpp"
#include "common/dds/transport.hpp"
#include "common/lockstep/lockstep.hpp"
#include "common/lockstep/record_batch.hpp"
#include "common/paths/paths.hpp"
#include "nodes/topics.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace dds = scole::dds;
namespace ls = scole::lockstep;

// Makes an endpoint; one the vendor refuses (access control) is null, its topic in `refused`.
template <class Make>
auto try_make(Make make, const char* topic, std::vector<std::string>& refused) -> decltype(make()) {
  try {
    return make();
  } catch (const std::exception& e) {
    std::cerr << "scole-outsider: " << topic << ": refused: " << e.what() << "\n";
    refused.push_back(topic);
    return nullptr;
  }
}

template <class T>
void forge(T& s, long long step) {
  s.step = step;
  if constexpr (std::is_same_v<T, dds::CommandSample>) {
    for (double& v : s.values) v = v * 1000 + 1;
  } else {
    for (double& v : s.F_start) v = v * 1000 + 1;
    for (double& v : s.force_end) v = v * 1000 + 1;
    for (double& v : s.Fc) v = v * 1000 + 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string run_id, mode = "--forge", vendor = "cyclone", identity, identity_of;
  int domain = -1;
  double timeout_s = 120;
  long long stop_after = -1, die_after = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--run" && i + 1 < argc)
      run_id = argv[++i];
    else if (a == "--forge" || a == "--listen" || a == "--early" || a == "--blind")
      mode = a;
    else if (a == "--domain" && i + 1 < argc)
      domain = std::stoi(argv[++i]);
    else if (a == "--dds" && i + 1 < argc)
      vendor = argv[++i];
    else if (a == "--identity" && i + 1 < argc)
      identity = argv[++i];
    else if (a == "--identity-of" && i + 1 < argc)
      identity_of = argv[++i];
    else if (a == "--timeout-s" && i + 1 < argc)
      timeout_s = std::stod(argv[++i]);
    else if (a == "--stop-after" && i + 1 < argc)
      stop_after = std::stoll(argv[++i]);
    else if (a == "--die-after" && i + 1 < argc)
      die_after = std::stoll(argv[++i]);
    else {
      std::cerr << "usage: scole-outsider --run RUN_ID [--forge | --blind | --early --domain D "
                   "[--dds V] | --listen "
                   "[--stop-after N | --die-after N]] [--identity DIR | --identity-of NAME] "
                   "[--timeout-s S]\n";
      return 2;
    }
  }
  const auto t0 = Clock::now();
  const auto limit = std::chrono::duration<double>(timeout_s);
  const std::string reg = scole::run_registry_dir() + "/" + run_id + ".json";
  if (mode == "--early") {
    if (domain < 0) {
      std::cerr << "scole-outsider: --early needs --domain\n";
      return 2;
    }
    dds::apply_config("loopback");
    auto part =
        dds::make_participant(dds::vendor_from_string(vendor), static_cast<std::uint32_t>(domain));
    auto w_state = part->make_writer<dds::PlantStateSample>(scole::kTopicPlantState);
    auto w_meas = part->make_writer<dds::MeasurementSample>(scole::kTopicMeasurement, {true});
    auto w_cmd = part->make_writer<dds::CommandSample>(scole::kTopicCommand, {true});
    auto w_shadow = part->make_writer<dds::CommandSample>(scole::kTopicShadowCommand);
    auto w_man = part->make_writer<dds::ManeuverCommandSample>(scole::kTopicManeuverCommand);
    auto w_force = part->make_writer<dds::ActuatorForceSample>(scole::kTopicActuatorForce);
    auto w_design = part->make_writer<dds::DesignModelSampleData>(scole::kTopicDesign, {true});
    auto r_state = part->make_reader<dds::PlantStateSample>(scole::kTopicPlantState);
    auto r_meas = part->make_reader<dds::MeasurementSample>(scole::kTopicMeasurement, {true});
    auto r_cmd = part->make_reader<dds::CommandSample>(scole::kTopicCommand, {true});
    auto r_shadow = part->make_reader<dds::CommandSample>(scole::kTopicShadowCommand);
    auto r_man = part->make_reader<dds::ManeuverCommandSample>(scole::kTopicManeuverCommand);
    auto r_force = part->make_reader<dds::ActuatorForceSample>(scole::kTopicActuatorForce);
    auto r_design = part->make_reader<dds::DesignModelSampleData>(scole::kTopicDesign, {true});
    dds::DesignModelSampleData forged;  // the run's id, and a model of nothing
    forged.run_id = run_id;
    forged.n_modes = 1;
    forged.omega_rad_s = {1e3};
    w_design->write(forged);
    std::cout << nlohmann::json{{"mode", "early"}, {"participant", part->id().hex()}}.dump()
              << std::endl;
    bool registered = false;
    while (Clock::now() - t0 < limit) {  // polling a file: the run is another process
      const bool now = std::filesystem::exists(reg);
      if (registered && !now) return 0;
      registered = registered || now;
      std::this_thread::sleep_for(20ms);
    }
    std::cerr << "scole-outsider: run " << run_id << " did not register and end in time\n";
    return 1;
  }
  // The run registers itself once it steps; wait for it (polling a file: the run is another
  // process, there is no other signal to wait on).
  while (!std::filesystem::exists(reg)) {
    if (Clock::now() - t0 > limit) {
      std::cerr << "scole-outsider: no run " << run_id << " registered in " << reg << "\n";
      return 1;
    }
    std::this_thread::sleep_for(20ms);
  }
  nlohmann::json j;
  for (int tries = 0;; ++tries) {  // the entry may be half written at first
    try {
      std::ifstream f(reg);
      j = nlohmann::json::parse(f);
      break;
    } catch (const std::exception&) {
      if (tries > 100) return 1;
      std::this_thread::sleep_for(10ms);
    }
  }
  const long long steps = j.at("steps").get<long long>();
  const std::string config_dir = j.value("config_dir", std::string());
  const std::string profile = j.value("dds_profile", std::string("loopback"));
  if (config_dir.empty())
    dds::apply_config(profile);
  else
    dds::apply_config(profile, config_dir);
  // --identity-of NAME: the folder of NAME in the run's own secure/ (from its registry entry).
  if (!identity_of.empty()) identity = j.value("secure_dir", std::string()) + "/" + identity_of;
  dds::Security sec;
  if (!identity.empty()) {
    sec = dds::Security::in_dir(identity);
    try {
      sec.check("--identity " + identity);
    } catch (const std::exception& e) {
      std::cerr << "scole-outsider: " << e.what() << "\n";
      return 2;
    }
  }
  std::unique_ptr<dds::Participant> part;
  try {
    part = dds::make_participant(dds::vendor_from_string(j.at("dds").get<std::string>()),
                                 j.at("domain").get<std::uint32_t>(), sec);
  } catch (const std::exception& e) {
    std::cout << nlohmann::json{{"mode", mode.substr(2)}, {"participant_refused", e.what()}}.dump()
              << std::endl;
    return 0;
  }
  std::vector<std::string> refused;
  auto r_cmd =
      try_make([&] { return part->make_reader<dds::CommandSample>(scole::kTopicCommand, {true}); },
               scole::kTopicCommand, refused);
  auto r_force = try_make(
      [&] { return part->make_reader<dds::ActuatorForceSample>(scole::kTopicActuatorForce); },
      scole::kTopicActuatorForce, refused);
  auto r_state =
      try_make([&] { return part->make_reader<dds::PlantStateSample>(scole::kTopicPlantState); },
               scole::kTopicPlantState, refused);
  auto r_meas = try_make(
      [&] { return part->make_reader<dds::MeasurementSample>(scole::kTopicMeasurement, {true}); },
      scole::kTopicMeasurement, refused);
  std::unique_ptr<dds::Writer<dds::CommandSample>> w_cmd;
  std::unique_ptr<dds::Writer<dds::ActuatorForceSample>> w_force;
  std::unique_ptr<dds::Writer<dds::RecordBatchSample>> w_record;
  std::vector<std::string> refused_writers;
  if (mode != "--listen") {
    w_cmd = try_make(
        [&] { return part->make_writer<dds::CommandSample>(scole::kTopicCommand, {true}); },
        scole::kTopicCommand, refused_writers);
    w_force = try_make(
        [&] { return part->make_writer<dds::ActuatorForceSample>(scole::kTopicActuatorForce); },
        scole::kTopicActuatorForce, refused_writers);
    w_record = try_make(
        [&] { return part->make_writer<dds::RecordBatchSample>(scole::kTopicRecordPlantState); },
        scole::kTopicRecordPlantState, refused_writers);
  }
  // What the run's readers of those topics matched (an unauthenticated writer matches none).
  // The most readers of the run each writer matched (its own reader of the topic aside).
  std::size_t matched_cmd = 0, matched_force = 0;
  auto others = [](std::size_t n, bool own) { return n > (own ? 1u : 0u) ? n - (own ? 1 : 0) : 0; };
  auto note_matched = [&] {
    if (w_cmd)
      matched_cmd = std::max(matched_cmd, others(w_cmd->matched_readers(), r_cmd != nullptr));
    if (w_force)
      matched_force =
          std::max(matched_force, others(w_force->matched_readers(), r_force != nullptr));
  };
  std::vector<dds::Source> from;
  std::vector<dds::CommandSample> cmds;
  std::vector<dds::ActuatorForceSample> forces;
  std::vector<dds::PlantStateSample> states;
  std::vector<dds::MeasurementSample> meas;
  long long seen = 0, written = 0;
  long long cmd_from = 0, force_from = 0, state_from = 0;  // the next step to forge from
  long long blind_from = 0;                                // the next step to write blind
  // Blind writes begin once a writer matched a reader of the run (what it writes before goes
  // nowhere, but for the last sample of each instance, which a durable writer keeps for the
  // readers that match later), or 1 s after the writers were made (one that matches none,
  // being unauthenticated, writes all the same).
  const auto t_writers = Clock::now();
  while (std::filesystem::exists(reg) && Clock::now() - t0 < limit) {
    cmds.clear();
    forces.clear();
    states.clear();
    meas.clear();
    from.clear();
    if (r_cmd) r_cmd->take_from(cmds, &from, 5ms);
    if (r_force) r_force->take_from(forces, &from, r_cmd ? 0ns : std::chrono::nanoseconds(5ms));
    if (r_state) r_state->take_from(states, &from, 0ns);
    if (r_meas) r_meas->take_from(meas, &from, 0ns);
    // Its own samples (its readers match its own writers) are not seen from the run.
    for (const auto& s : from) seen += s != part->id();
    note_matched();
    if (stop_after >= 0 && seen >= stop_after) {
      std::cout << nlohmann::json{{"mode", "stopped"}, {"seen", seen}}.dump() << std::endl;
      stop_after = -1;
      ::raise(SIGSTOP);
    }
    if (die_after >= 0 && seen >= die_after) {
      std::cout << nlohmann::json{{"mode", "killed"}, {"seen", seen}}.dump() << std::endl;
      ::raise(SIGKILL);
    }
    if (!w_cmd && !w_force && !w_record) continue;
    try {
      // Blind: a batch of steps a pass, written whether or not anyone matched.
      const bool blind = mode == "--blind" &&
                         (matched_cmd > 0 || matched_force > 0 || Clock::now() - t_writers > 1s);
      for (long long k = blind_from; blind && k < steps && k < blind_from + 50; ++k) {
        if (w_cmd) {
          w_cmd->write(dds::CommandSample{run_id, "udc10", k, std::vector<double>(10, 1.0)});
          ++written;
        }
        if (w_force) {
          dds::ActuatorForceSample f;
          f.run_id = run_id;
          f.step = k;
          f.dt_s = 0.01;
          for (auto* v :
               {&f.F_start, &f.Fc, &f.a, &f.b, &f.command_total, &f.feedback, &f.force_end})
            v->assign(10, 1.0);
          w_force->write(f);
          ++written;
        }
      }
      if (blind) blind_from = std::min(steps, blind_from + 50);
      // Every step not forged yet, ahead of the real samples (a forgery that arrives first
      // must not take the step's place), then the step just seen once more.
      for (auto& c : cmds) {
        if (c.run_id != run_id || !w_cmd) continue;
        for (long long k = std::max<long long>(cmd_from, c.step); k < steps && k < c.step + 128;
             ++k) {
          dds::CommandSample f = c;
          forge(f, k);
          w_cmd->write(f);
          ++written;
        }
        cmd_from = std::max<long long>(cmd_from, c.step + 128);
      }
      for (auto& a : forces) {
        if (a.run_id != run_id || !w_force) continue;
        for (long long k = std::max<long long>(force_from, a.step); k < steps && k < a.step + 128;
             ++k) {
          dds::ActuatorForceSample f = a;
          forge(f, k);
          w_force->write(f);
          ++written;
        }
        force_from = std::max<long long>(force_from, a.step + 128);
      }
      // Record batches of two states each (within one datagram), ahead of the plant's own.
      for (auto& s : states) {
        if (s.run_id != run_id || !w_record || mode != "--forge") continue;
        for (long long k = std::max<long long>(state_from, s.step + 1);
             k <= steps && k < s.step + 129; k += 2) {
          dds::RecordBatchSample b;
          b.run_id = run_id;
          for (long long j = k; j < k + 2 && j <= steps; ++j) {
            dds::PlantStateSample f = s;
            f.step = j;
            for (double& v : f.x) v = v * 1000 + 1;
            ls::append(b, f);
          }
          w_record->write(b);
          ++written;
        }
        state_from = std::max<long long>(state_from, s.step + 129);
      }
    } catch (const std::exception& e) {
      std::cerr << "scole-outsider: " << e.what() << "\n";
    }
  }
  std::cout << nlohmann::json{{"mode", mode.substr(2)},
                              {"seen", seen},
                              {"forged", written},
                              {"participant", part->id().hex()},
                              {"authenticated", sec.enabled()},
                              {"refused_readers", refused},
                              {"refused_writers", refused_writers},
                              {"matched_max",
                               {{"command", matched_cmd}, {"actuator_force", matched_force}}}}
                   .dump()
            << std::endl;
  return 0;
}
