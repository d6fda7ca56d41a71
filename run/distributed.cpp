#include "run/distributed.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>

#include "common/dds/config.hpp"
#include "common/lockstep/cost.hpp"
#include "common/lockstep/lockstep.hpp"
#include "common/lockstep/record_batch.hpp"
#include "common/paths/paths.hpp"
#include "common/proof/proof.hpp"
#include "nodes/components.hpp"
#include "nodes/topics.hpp"
#include "record/record.hpp"
#include "run/faults.hpp"
#include "run/grants.hpp"
#include "run/launch.hpp"
#include "run/measurements.hpp"
#include "run/members.hpp"
#include "run/pacing.hpp"
#include "run/ports.hpp"
#include "run/registry.hpp"
#include "run/summary.hpp"
#include "run/swaps.hpp"
#include "scenario/roster.hpp"
#include "security/secure.hpp"

namespace scole::distributed {

static_assert(lockstep::kMaxSteps == kMaxScenarioSteps,
              "a member's --steps bound is the scenario's");

namespace {

// Cyclone sends a sample to its readers' participants one after the other, in the order of
// their locators (a writer's address set is ordered by locator: on one host, by port, so by
// participant index). The orchestrator's participant is created first and so took index 0:
// every chain sample went to the recorder before it went to the next process of the chain.
// The orchestrator takes the highest index that the profile's discovery probes instead
// (MaxAutoParticipantIndex - 1, 59 with config/cyclonedds-*.xml); the members keep `auto`.
// Nothing without a MaxAutoParticipantIndex in the profile, or if that index is taken (then
// the automatic one). Measured: fig6 over Cyclone 1.07x the steps/s (docs/performance.md).
std::unique_ptr<dds::Participant> make_orchestrator_participant(dds::Vendor vendor,
                                                                std::uint32_t domain,
                                                                const dds::Security& sec,
                                                                std::chrono::milliseconds lease) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  int index = -1;
  if (vendor == dds::Vendor::Cyclone && uri != nullptr &&
      std::string(uri).rfind("file://", 0) == 0) {
    std::ifstream in(std::string(uri).substr(7));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string tag = "<MaxAutoParticipantIndex>";
    const auto at = text.find(tag);
    if (at != std::string::npos) index = std::atoi(text.c_str() + at + tag.size()) - 1;
  }
  if (index < 1) return dds::make_participant(vendor, domain, sec, lease);
  const std::string saved = uri;
  ::setenv("CYCLONEDDS_URI",
           (saved + ",<Discovery><ParticipantIndex>" + std::to_string(index) +
            "</ParticipantIndex></Discovery>")
               .c_str(),
           1);
  std::unique_ptr<dds::Participant> p;
  try {
    p = dds::make_participant(vendor, domain, sec, lease);
  } catch (const std::exception&) {
    // The index is taken on this host and domain: the automatic one, as every member.
  }
  ::setenv("CYCLONEDDS_URI", saved.c_str(), 1);  // the members started from here: auto
  return p ? std::move(p) : dds::make_participant(vendor, domain, sec, lease);
}

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::string self_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

class ProgressBar {
 public:
  ProgressBar(bool on, long long total) : on_(on && ::isatty(STDERR_FILENO)), total_(total) {}
  void show(long long k) {
    if (!on_ || total_ <= 0) return;
    const int pct = static_cast<int>(100 * k / total_);
    if (pct == last_) return;
    last_ = pct;
    char bar[41];
    const int n = pct * 40 / 100;
    for (int i = 0; i < 40; ++i) bar[i] = i < n ? '#' : '.';
    bar[40] = '\0';
    std::fprintf(stderr, "\r[%s] %3d%% step %lld/%lld", bar, pct, k, total_);
    std::fflush(stderr);
  }
  void done() {
    if (on_ && last_ >= 0) std::fprintf(stderr, "\n");
  }

 private:
  bool on_;
  long long total_;
  int last_ = -1;
};

// Throws std::invalid_argument naming what cannot run, before anything starts.
void check_before_start(const Options& o, const Scenario& sc, const RunSetup& setup,
                        const std::string& bin) {
  for (const auto& kind : component_kinds()) {
    const std::string exe = bin + "/scole-" + kind.name;
    if (::access(exe.c_str(), X_OK) != 0)
      throw std::invalid_argument("component executable " + exe + " not found");
  }
  for (size_t i = 0; i < sc.launch.size(); ++i)
    if (!sc.launch[i].exe.empty() && ::access(sc.launch[i].exe.c_str(), X_OK) != 0)
      throw std::invalid_argument(sc.source_path + ": 'launch[" + std::to_string(i) +
                                  "].exe' = \"" + sc.launch[i].exe + "\": not an executable file");
  // Every controller, standbys included, must be buildable from the design model.
  // (An external law is its own process's: nothing here can build it.)
  check_controllers(sc, setup.design);
  if (!o.run_id.empty())
    for (char ch : o.run_id)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.'))
        throw std::invalid_argument("--run-id " + o.run_id +
                                    ": only letters, digits, '-', '_', '.'");
  dds::apply_config(o.dds_profile);  // throws naming a missing profile, before anything starts
  // The processes started here read the same data (a component built outside the project
  // has no data directory of its own).
  ::setenv("SCOLE_DATA_DIR", data_dir().c_str(), 0);
}

std::string make_run_id(const Options& o, const Scenario& sc) {
  if (!o.run_id.empty()) return o.run_id;
  return sc.name + "-" + std::to_string(::getpid()) + "-" +
         std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count());
}

// The DDS Security mode of a run: --secure, else the scenario's. A mixed run's Cyclone and Fast
// DDS participants authenticate each other (the certificates of secure.cpp, vendor_subject).
secure::Mode secure_mode(const Options& o, const Scenario& sc) {
  return o.secure.empty()
             ? secure::mode_from_string(sc.secure, sc.source_path + ": 'scenario.secure'")
             : secure::mode_from_string(o.secure, "--secure");
}

// A secured run's files (secure.hpp): <out>/secure, or, for a run that writes no files, a
// temporary folder removed with the run. Written before any participant exists.
class SecureFiles {
 public:
  SecureFiles(secure::Mode mode, const Options& o, const RunSetup& setup, int domain,
              const std::string& run_id) {
    if (mode == secure::Mode::None) return;
    if (o.out_dir.empty()) {
      char tmpl[] = "/tmp/scole-secure-XXXXXX";
      if (::mkdtemp(tmpl) == nullptr)
        throw std::runtime_error("mkdtemp(/tmp/scole-secure-XXXXXX) failed");
      root_ = std::string(tmpl) + "/secure";
      temp_ = tmpl;
    } else {
      root_ = std::filesystem::absolute(o.out_dir).lexically_normal().string() + "/secure";
    }
    auto access = member_ports(setup);
    access[secure::kOrchestrator] = secure::orchestrator_access(access);
    access[secure::kSwap] = secure::swap_access();
    // A mixed run's governance leaves whole messages unprotected (secure.hpp).
    secure::write_run_security(root_, mode, domain, run_id, access, o.dds == "mixed");
  }
  ~SecureFiles() {
    std::error_code ec;
    if (!temp_.empty()) std::filesystem::remove_all(temp_, ec);
  }
  SecureFiles(const SecureFiles&) = delete;
  SecureFiles& operator=(const SecureFiles&) = delete;
  const std::string& root() const { return root_; }  // empty: not secured
  dds::Security of(const std::string& participant) const {
    return root_.empty() ? dds::Security{} : secure::security_of(root_, participant);
  }

 private:
  std::string root_, temp_;
};

// The members: one of each kind in the table (plant, sensors, maneuver, actuators), then an
// instance kind's members, the instances the run starts with (the controllers).
Members startup_members(const Scenario& sc) {
  Members members;
  for (const auto& kind : component_kinds())
    if (!kind.per_instance) {
      Member m;
      m.name = m.component = kind.name;
      members.list.push_back(m);
    }
  for (const auto& inst : startup_instances(sc)) members.list.push_back(controller_member(inst));
  return members;
}

// Discovery and the ready handshake, until every member is ready or the run failed.
void await_ready(const Options& o, Clock::time_point deadline, Members& members,
                 StatusBoard& status, Processes& procs, Faults& faults, Grants& grants,
                 const Identities& ids) {
  auto all_ready = [&]() {
    for (const auto& m : members.list)
      if (!m.gone && !status.ready(m)) return false;
    return true;
  };
  auto reap_startup = [&]() {
    for (auto& m : members.list)
      if (!m.joined && m.child.running && !procs.reap(m.child)) {
        faults.fail(m.name, -1, exit_cause(m.child));
        return true;
      }
    return false;
  };
  while (!faults.failed() && !all_ready()) {
    status.read(50ms);
    if (reap_startup()) break;
    faults.check_leases();
    // A member said Starting: every node learns its participant before it counts matches.
    if (grants.set_members(ids)) grants.write_roster();
    if (SignalGuard::received())
      faults.fail("orchestrator", -1,
                  "interrupted by signal " + std::to_string(SignalGuard::received()));
    if (Clock::now() > deadline)
      for (const auto& m : members.list)
        if (!status.ready(m)) {
          faults.fail(m.name, -1,
                      std::string(m.joined ? "did not join" : "not ready") + " in " +
                          std::to_string(o.startup_timeout_s) + " s");
          break;
        }
  }
}

// The parts of a run that the stepping loop drives.
struct Parts {
  const Scenario& sc;
  const Roster& roster;
  Members& members;
  StatusBoard& status;
  Grants& grants;
  Record& record;
  Identities& ids;
  SwapDesk& swaps;
  Faults& faults;
  MeasurementTap& measurements;
  Pacer& pacer;
  RegistryEntry& registry;
};

// Every step recorded and every member that the last step needs says so (a standby or
// shadow controller is ended with the run, whatever it is doing).
bool run_done(const Parts& p) {
  const long long steps = p.sc.steps;
  if (p.record.recorded() != steps) return false;
  for (const auto& m : p.members.list)
    if (Members::needed(m, p.roster, steps - 1) && !p.status.done(m.name)) return false;
  return true;
}

// The lock-stepped run: grant ahead, record, watch; until done or failed.
void run_steps(const Options& o, Parts& p) {
  ProgressBar bar(o.progress, p.sc.steps);
  p.record.touch();
  while (!p.faults.failed()) {
    // Batching: while the grants are well ahead of the record the run does not wait for
    // us, so take several steps per wake-up (this halves the orchestrator's CPU time, which
    // on two cores is the chain's). Pacing only: no sample or decision depends on it.
    if (o.record_batch_us > 0 && p.grants.granted() - p.record.recorded() > o.grant_window / 4)
      ::usleep(static_cast<useconds_t>(o.record_batch_us));
    auto wait = std::chrono::nanoseconds(20ms);
    if (p.pacer.enabled() && p.grants.granted() < p.grants.last())
      wait = std::clamp<std::chrono::nanoseconds>(
          p.pacer.slot_start(p.grants.granted() + 1) - Clock::now(), 0ns, 20ms);
    const long long before = p.record.recorded();
    p.record.drain(wait);
    p.record.record_complete();
    p.measurements.drain(p.record.recorder());
    if (p.pacer.enabled() && p.record.recorded() != before)
      p.pacer.completed(p.record.recorded() - 1, Clock::now());
    bar.show(std::max<long long>(p.record.recorded(), 0));
    if (!p.pacer.enabled())
      p.grants.follow(p.record.recorded());
    else if (p.grants.follow_paced(p.record.recorded(), p.pacer.grantable(Clock::now())))
      p.record.touch();  // a step granted now is due only from now on
    p.swaps.poll(p.faults.fallback_pending(), p.record.recorded());
    p.faults.check_reports();
    // A member joined or started anew: every node learns its participant at once.
    if (p.grants.set_members(p.ids)) p.grants.write();
    p.registry.renew();
    if (run_done(p) || p.faults.failed()) break;
    if (SignalGuard::received()) {
      p.faults.fail("orchestrator", p.record.recorded() + 1,
                    "interrupted by signal " + std::to_string(SignalGuard::received()));
      break;
    }
    p.faults.check_deaths();
    p.faults.check_leases();
    p.faults.check_stall();
  }
  bar.done();
}

// After the finish grant: waits (bounded, on DDS) for the processes to end, then kills by PID
// whatever still runs.
void end_processes(bool ok, Members& members, StatusBoard& status, Processes& procs) {
  // After a failure the survivors are killed at once (a run that failed has nothing left to
  // wait for; a joined one ends on the finish grant, or when the grant writer is gone).
  const auto end_deadline = Clock::now() + 3s;
  while (ok) {
    bool any = false;
    for (auto& m : members.list)
      if (!m.joined) any = procs.reap(m.child) || any;
    if (!any || Clock::now() > end_deadline) break;
    status.read(10ms);  // a bounded wait on DDS, not a sleep
  }
  // All at once (SIGKILL), then reaped: a killed process takes a while to go (its memory).
  for (auto& m : members.list)
    if (!m.joined) procs.signal_kill(m.child);
  for (auto& m : members.list)
    if (!m.joined) procs.kill(m.child);
}

}  // namespace

std::map<std::string, dds::Vendor> vendors_for(const std::string& dds) {
  if (dds != "cyclone" && dds != "fastdds" && dds != "mixed")
    throw std::invalid_argument("--dds " + dds + ": expected cyclone, fastdds or mixed");
  const auto C = dds::Vendor::Cyclone, F = dds::Vendor::FastDds;
  std::map<std::string, dds::Vendor> v{{"orchestrator", dds == "fastdds" ? F : C}};
  for (const auto& kind : component_kinds())
    v[kind.name] = dds == "mixed" ? (kind.mixed_on_fastdds ? F : C) : v["orchestrator"];
  return v;
}

namespace {

// Entries of runs whose orchestrator is gone (killed, or stopped past its lease) go now; each
// is said on stderr unless `keep` takes it.
void remove_stale_entries(const std::function<bool(const StaleEntry&)>& keep = nullptr) {
  for (const auto& e : clean_stale_entries())
    if (!keep || !keep(e))
      std::fprintf(stderr, "scole: removed the stale registry entry of run %s (%s): %s\n",
                   e.run_id.c_str(), e.path.c_str(), e.reason.c_str());
}

// Every member's liveliness lease: --lease-s, else the scenario's.
std::chrono::milliseconds lease_of(const Options& o, const Scenario& sc) {
  const double lease_s = o.lease_s > 0 ? o.lease_s : sc.faults.lease_s;
  if (!(lease_s >= 0.1 && lease_s <= 60))
    throw std::invalid_argument("--lease-s " + std::to_string(lease_s) + ": expected 0.1..60");
  return std::chrono::milliseconds(std::lround(lease_s * 1000));
}

constexpr int kSwapRequestSamples = 4096;

// The orchestrator's participant and endpoints. With the lease as the participant's too: a
// Fast DDS member sees the orchestrator gone when its participant is dropped
// (dds::make_participant), a Cyclone member when either the participant or the grant writer's
// lease expires.
struct Endpoints {
  Endpoints(dds::Vendor vendor, int domain, const dds::Security& sec,
            std::chrono::milliseconds lease)
      : part(make_orchestrator_participant(vendor, static_cast<uint32_t>(domain), sec, lease)),
        // The members end on their own when the grant writer loses its lease (the
        // orchestrator died or stopped).
        w_grant(part->make_writer<dds::StepGrantSample>(lockstep::kTopicGrant, {true, 0, lease})),
        // Requesting the lease: Fast DDS tracks the writers' liveliness only then.
        r_status(part->make_reader<dds::StatusSample>(lockstep::kTopicStatus, {true, 0, lease})),
        r_state(part->make_reader<dds::RecordBatchSample>(scole::kTopicRecordPlantState)),
        r_force(part->make_reader<dds::RecordBatchSample>(scole::kTopicRecordActuatorForce)),
        r_shadow(part->make_reader<dds::CommandSample>(scole::kTopicShadowCommand)),
        // Room for 2 s of an outsider's requests at 2000/s (about 1 MB) while the loop is busy
        // (a swap begun starts processes): a full Cyclone reader holds back every sample the
        // orchestrator receives, the members' Status among them.
        r_swap(part->make_reader<dds::SwapRequestSample>(scole::kTopicSwapRequest,
                                                         {false, 0, {}, kSwapRequestSamples})),
        w_reply(part->make_writer<dds::SwapReplySample>(scole::kTopicSwapReply, {true, 0, lease})) {
  }
  std::unique_ptr<dds::Participant> part;
  std::unique_ptr<dds::Writer<dds::StepGrantSample>> w_grant;
  std::unique_ptr<dds::Reader<dds::StatusSample>> r_status;
  std::unique_ptr<dds::Reader<dds::RecordBatchSample>> r_state, r_force;
  std::unique_ptr<dds::Reader<dds::CommandSample>> r_shadow;
  std::unique_ptr<dds::Reader<dds::SwapRequestSample>> r_swap;
  std::unique_ptr<dds::Writer<dds::SwapReplySample>> w_reply;
};

// Discovery, the ready handshake and the orchestrator's own endpoints matched, within the
// startup timeout.
void start_up(const Options& o, Clock::time_point wall0, Members& members, StatusBoard& status,
              Processes& procs, Faults& faults, Grants& grants, Record& record,
              MeasurementTap& measurements, const Identities& ids) {
  const auto deadline = wall0 + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(o.startup_timeout_s));
  await_ready(o, deadline, members, status, procs, faults, grants, ids);
  if (faults.failed()) return;
  const auto controllers = static_cast<size_t>(std::count_if(
      members.list.begin(), members.list.end(), [](const Member& m) { return m.controller; }));
  const auto left = deadline - Clock::now();
  if (!(grants.wait_for_readers(members.list.size(), left) &&
        record.wait_for_writers(controllers, left) && measurements.wait_for_writers(left)))
    faults.fail("orchestrator", -1, "own endpoints not matched at startup");
}

// What `scole swap` finds the run by (the registry entry).
nlohmann::json registry_json(const Options& o, const std::string& run_id, int domain,
                             dds::Vendor vendor, const std::string& scenario_path,
                             const Scenario& sc, const std::string& secure_root,
                             const std::pair<std::string, std::string>& run_and_swap_key,
                             const dds::Source& orchestrator) {
  return {{"run_id", run_id},
          {"run_key", run_and_swap_key.first},
          {"swap_key", run_and_swap_key.second},
          {"orchestrator_id", orchestrator.hex()},
          {"domain", domain},
          {"dds", std::string(dds::to_string(vendor))},
          {"dds_profile", o.dds_profile},
          {"scenario", scenario_path},
          {"steps", sc.steps},
          {"config_dir", std::filesystem::absolute(dds::config_dir()).string()},
          {"data_dir", data_dir()},
          {"grant_window", o.grant_window},
          {"record_batch", o.record_batch},
          {"secure_dir", secure_root}};
}

// The first grants: the swap list, the members' participants and, unless paced (then no step
// is granted before its slot), the window.
void first_grants(Pacer& pacer, Grants& grants, const Roster& roster, const Identities& ids,
                  const Faults& faults) {
  grants.set_swaps(roster);
  if (pacer.enabled()) {
    pacer.start(Clock::now());
    grants.limit(0);
  }
  grants.set_members(ids);
  if (!faults.failed()) grants.write();
}

// The options' numbers, before anything is read or started.
void check_numbers(const Options& o) {
  if (o.grant_window < 1) throw std::invalid_argument("grant window: expected >= 1");
  lockstep::checked_record_batch(o.record_batch, "--record-batch");
  if (o.domain > lockstep::kMaxDomain)
    throw std::invalid_argument("--domain " + std::to_string(o.domain) + ": expected 0.." +
                                std::to_string(lockstep::kMaxDomain));
}

// The DDS participants of a run on this host at its start, each with a participant index:
// the orchestrator's and one for each member it starts first.
int participants_at_start(const Scenario& sc) {
  return static_cast<int>(startup_members(sc).list.size()) + 1;
}

// Says so when the run's domain is one another process on this host claims too.
void note_shared(const DomainLock& domain, const std::string& run_id) {
  if (domain.shared())
    std::fprintf(stderr,
                 "scole: note: every DDS domain of 100..149 that this user's runs leave free is "
                 "claimed by another process on this host; run %s shares domain %d\n",
                 run_id.c_str(), domain.domain());
}

void announce(const Options& o, const std::string& run_id, int domain) {
  if (o.announce)
    std::fprintf(stderr, "run %s on DDS domain %d (swap: scole swap --run %s --to CONTROLLER)\n",
                 run_id.c_str(), domain, run_id.c_str());
}

// The summary's keys of a distributed run's options: the measurements kept, pacing, DDS
// Security, the CPUs.
void add_extras(nlohmann::json& extra, const MeasurementTap& measurements, const Pacer& pacer,
                secure::Mode mode, const ChainAffinity& affinity) {
  extra["measurement_rows"] = measurements.recorded() + 1;
  if (pacer.enabled()) extra["realtime"] = pacer.summary();
  if (mode != secure::Mode::None) extra["secure"] = secure::to_string(mode);
  if (affinity.enabled())
    extra["pin_chain"] = {{"chain", cpu_list(affinity.chain)}, {"rest", cpu_list(affinity.rest)}};
}

// The steps are over: the orchestrator's cost account written; the seconds they took.
double end_stepping(const Scenario& sc, Clock::time_point t_run0) {
  lockstep::cost::end();
  lockstep::cost::write("orchestrator", "orchestrator", sc.steps);
  return std::chrono::duration<double>(Clock::now() - t_run0).count();
}

// The summary's keys of a distributed run: summary_extra's, the options' (add_extras) and the
// swap requests dropped without a proof.
nlohmann::json run_extra(const Options& o, Parts& p,
                         const std::map<std::string, dds::Vendor>& vendors,
                         const std::string& run_id, int domain, double lockstep_s,
                         secure::Mode mode, const ChainAffinity& affinity) {
  nlohmann::json extra =
      summary_extra({p.sc, p.status, p.members, p.roster, vendors, o.dds, run_id, domain,
                     lockstep_s, p.record.recorded(), o.grant_window, p.swaps.refused(),
                     p.faults.restarts(), p.record.shadow_rows(), &p.ids});
  add_extras(extra, p.measurements, p.pacer, mode, affinity);
  extra["swap_requests_unproven"] = p.swaps.unproven();
  return extra;
}

// Ends every process: the finish grant, then by PID whatever is still running.
// What the record still takes once the steps are done (the shadow commands, the last
// measurements, the swap requests still open: refused), then the end of every process.
void end_run(Parts& p, RecordComponent& recorder, Processes& procs) {
  p.record.write_shadow(p.sc.steps, nullptr);
  p.measurements.drain(recorder);
  p.swaps.end_of_run();
  p.grants.finish();
  end_processes(!p.faults.failed(), p.members, p.status, procs);
  // Joined members end on the finish grant: it must reach them before the writer goes.
  if (!p.faults.failed() && std::any_of(p.members.list.begin(), p.members.list.end(),
                                        [](const Member& m) { return m.joined; }))
    p.grants.acknowledged(3s);
}

}  // namespace

nlohmann::json run_distributed(const Options& o) {
  const auto wall0 = Clock::now();
  const auto vendors = vendors_for(o.dds);
  const ChainAffinity affinity = chain_affinity(o.pin_chain);
  check_numbers(o);
  const std::string scenario_path = std::filesystem::absolute(o.scenario_path).string();
  const Scenario sc = load_for_run(scenario_path, o.steps);
  const RunSetup setup = make_setup(sc);
  Roster roster(sc);
  const std::string bin = o.bin_dir.empty() ? self_dir() : o.bin_dir;
  check_before_start(o, sc, setup, bin);
  remove_stale_entries();
  const secure::Mode mode = secure_mode(o, sc);
  const std::chrono::milliseconds lease = lease_of(o, sc);
  const std::string run_id = make_run_id(o, sc);
  // The run id claimed before anything is started (a run of that id going on here is refused);
  // the entry is written once the run goes on.
  RegistryEntry registry(run_id, lease);
  DomainLock domain(o.domain, participants_at_start(sc));
  note_shared(domain, run_id);
  const SecureFiles secured(mode, o, setup, domain.domain(), run_id);
  SignalGuard signals;
  // The orchestrator (and every thread it makes from now on: its DDS participant's) off the
  // chain's CPU, until the run is over.
  const ProcessBinding bound(affinity);
  Endpoints ep(vendors.at("orchestrator"), domain.domain(), secured.of(secure::kOrchestrator),
               lease);
  RecordComponent recorder(setup, o.out_dir, o.record_dofs, o.record);
  MeasurementTap measurements(*ep.part, setup, run_id);

  // The run key: every grant proves the orchestrator with it, every Status its member. A
  // member started here reads it on its stdin (through a [[launch]] template too: ssh passes
  // stdin on); one that joins from the registry entry, or, joining at startup, from its file.
  const std::string run_key = proof::new_key();
  registry.write_key(run_key);

  Processes procs;  // declared after the endpoints: every child is ended before they go
  Members members = startup_members(sc);
  const Launcher launcher(
      sc,
      {scenario_path, run_id, bin, o.dds_profile, domain.domain(), vendors, o.grant_window,
       o.record_batch, lease, run_key, ep.part->id(), secured.root(), affinity},
      procs);
  for (auto& m : members.list) launcher.start(m);
  Identities ids;
  StatusBoard status(std::move(ep.r_status), run_id, run_key, members, ids);
  measurements.bind(&ids);
  Grants grants(std::move(ep.w_grant), run_id, sc.dt_ns, sc.steps - 1, o.grant_window, run_key);
  Record record(std::move(ep.r_state), std::move(ep.r_force), std::move(ep.r_shadow), sc, setup,
                recorder, run_id, o.out_dir, ids);
  Faults faults({sc, roster, members, status, launcher, procs, grants, record, o.step_deadline_s});
  start_up(o, wall0, members, status, procs, faults, grants, record, measurements, ids);

  const auto t_run0 = Clock::now();
  lockstep::cost::begin();
  Pacer pacer(o.realtime, sc.dt_ns);
  first_grants(pacer, grants, roster, ids, faults);
  // Where `scole swap` finds the run once it goes on, with the key its requests prove the owner.
  const std::string swap_key = proof::new_key();
  registry.write(registry_json(o, run_id, domain.domain(), vendors.at("orchestrator"),
                               scenario_path, sc, secured.root(), {run_key, swap_key},
                               ep.part->id()));
  announce(o, run_id, domain.domain());

  SwapDesk swaps({sc, setup, roster, members, status, launcher, procs, grants, run_id,
                  o.swap_startup_timeout_s, swap_key},
                 std::move(ep.r_swap), std::move(ep.w_reply));
  Parts parts{sc,  roster, members, status,       grants, record,
              ids, swaps,  faults,  measurements, pacer,  registry};
  run_steps(o, parts);
  const double lockstep_s = end_stepping(sc, t_run0);
  end_run(parts, recorder, procs);
  signals.restore();
  registry.remove();

  const nlohmann::json extra =
      run_extra(o, parts, vendors, run_id, domain.domain(), lockstep_s, mode, affinity);
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  return recorder.finish(faults.failure(), wall, extra);
}

namespace {

// The registry entries of the runs going on here (their orchestrator's pid alive), trusted
// alone (registry_entries()).
std::vector<nlohmann::json> runs_going_on() {
  std::vector<nlohmann::json> found;
  for (auto& [path, j] : registry_entries())
    if (::kill(j["pid"].get<int>(), 0) == 0) found.push_back(std::move(j));
  return found;
}

// The run a swap request is for: {run_id, its registry entry (null for a run on another
// host, given by --run and --domain)}.
std::pair<std::string, nlohmann::json> find_run(const SwapRequestOptions& o) {
  std::string run_id = o.run_id;
  if (!run_id.empty()) checked_run_id(run_id, "--run");
  // A run whose orchestrator is gone cannot swap: say so, and clean its entry.
  std::string stale_target;
  remove_stale_entries([&](const StaleEntry& e) {
    if (run_id.empty() || e.run_id != run_id || o.domain >= 0) return false;
    stale_target = "run '" + run_id + "' is not going on: its registry entry " + e.path +
                   " was stale (" + e.reason + "); removed it";
    return true;
  });
  if (!stale_target.empty()) throw std::invalid_argument(stale_target);
  const std::vector<nlohmann::json> found = runs_going_on();
  nlohmann::json reg;
  if (run_id.empty()) {
    if (found.size() != 1 || o.domain >= 0) {
      std::string ids;
      for (const auto& j : found) ids += " " + j["run_id"].get<std::string>();
      throw std::invalid_argument(
          found.empty()
              ? "no run is going on here (give --run and --domain for a run on another host)"
              : "several runs are going on; name one with --run:" + ids);
    }
    return {found[0]["run_id"], found[0]};
  }
  for (const auto& j : found)
    if (j["run_id"] == run_id) reg = j;
  if (reg.is_null() && o.domain < 0) {
    // An entry there that is not trusted (not a file of this user's alone): said, never used.
    try {
      read_private_file(registry_dir() + "/" + run_id + ".json");
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("run '" + run_id +
                                  "': its registry entry is not used: " + e.what());
    }
    throw std::invalid_argument("run '" + run_id + "' is not going on here (" + registry_dir() +
                                "); for a run on another host give --domain");
  }
  return {run_id, reg};
}

// Until the request's writer and the reply's reader have matched the orchestrator's
// participant (known from the registry entry; another participant's endpoints on the topics
// do not count), or, without it or where the transport cannot tell, any one; false at the
// deadline.
bool orchestrator_matched(dds::Writer<dds::SwapRequestSample>& w,
                          dds::Reader<dds::SwapReplySample>& r, const dds::Source& orchestrator,
                          Clock::time_point deadline) {
  auto has = [&](const std::optional<std::vector<dds::Source>>& s) {
    return std::find(s->begin(), s->end(), orchestrator) != s->end();
  };
  if (!orchestrator.known() || !w.matched_sources() || !r.matched_sources())
    return w.wait_for_readers(1, deadline - Clock::now()) &&
           r.wait_for_writers(1, deadline - Clock::now());
  while (!(has(w.matched_sources()) && has(r.matched_sources()))) {
    if (Clock::now() > deadline) return false;
    w.wait_for_readers(w.matched_readers() + 1, 10ms);  // until the next match, or 10 ms
  }
  return true;
}

// The run's swap key: --key-file's, else the registry entry's.
std::string swap_key_of(const SwapRequestOptions& o, const std::string& run_id,
                        const nlohmann::json& reg) {
  std::string key;
  if (!o.key_file.empty()) {
    std::ifstream in(o.key_file);
    if (!(in >> key)) throw std::invalid_argument("--key-file " + o.key_file + ": cannot read it");
  } else if (reg.is_object() && reg.contains("swap_key") && reg["swap_key"].is_string()) {
    key = reg["swap_key"].get<std::string>();
  } else {
    throw std::invalid_argument("run '" + run_id +
                                "': no swap key (not in this host's registry: give --key-file, "
                                "a file holding the 'swap_key' of the run's registry entry)");
  }
  try {
    (void)proof::make(key, {});
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument((o.key_file.empty()
                                     ? "run '" + run_id + "': the registry entry's swap_key"
                                     : "--key-file " + o.key_file) +
                                ": expected 64 hex digits");
  }
  return key;
}

// Takes the orchestrator's replies to `req` (written at t_req) until it refused or did the swap (or
// scheduled it, without wait_done), the run ended, or the time is up; `out` says which.
void await_reply(const SwapRequestOptions& o, const std::string& key,
                 const dds::SwapRequestSample& req, dds::Reader<dds::SwapReplySample>& replies,
                 Clock::time_point t0, Clock::time_point t_req, nlohmann::json& out) {
  namespace fs = std::filesystem;
  const auto limit =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout_s));
  std::vector<dds::SwapReplySample> buf;
  std::error_code ec;
  const std::string reg_file = registry_dir() + "/" + req.run_id + ".json";
  const bool local = fs::exists(reg_file, ec);
  out["reason"] = "no answer from the orchestrator in " + std::to_string(o.timeout_s) + " s";
  while (Clock::now() - t0 < limit) {
    // The run has ended (its registry entry is gone): take what it answered, then stop.
    const bool ended = local && !fs::exists(reg_file, ec);
    buf.clear();
    replies.take(buf, ended ? 200ms : 100ms);
    for (const auto& r : buf) {
      if (r.run_id != req.run_id || r.request_id != req.request_id) continue;
      // A reply without the orchestrator's proof is no answer (anyone can write one).
      if (!reply_proven(key, r)) {
        out["replies_unproven"] = out.value("replies_unproven", 0) + 1;
        continue;
      }
      const double after = std::chrono::duration<double>(Clock::now() - t_req).count();
      out["step"] = r.step;
      out["from"] = r.from;
      out["reason"] = r.reason;
      if (r.state == 0) {
        out["state"] = "refused";
        return;
      }
      if (r.state == 1) {
        out["state"] = "scheduled";
        out["scheduled_after_s"] = after;
        if (!o.wait_done) return;
      }
      if (r.state == 2) {
        out["state"] = "done";
        out["done_after_s"] = after;
        return;
      }
    }
    if (ended) {
      out["reason"] = "the run ended before the swap was done";
      return;
    }
  }
}

}  // namespace

nlohmann::json request_swap(const SwapRequestOptions& o) {
  auto [run_id, reg] = find_run(o);
  const int domain = o.domain >= 0 ? o.domain : reg["domain"].get<int>();
  const std::string profile = !o.dds_profile.empty()        ? o.dds_profile
                              : reg.contains("dds_profile") ? reg["dds_profile"].get<std::string>()
                                                            : "loopback";
  if (o.to.empty()) throw std::invalid_argument("--to: the controller to swap in is required");
  const std::string key = swap_key_of(o, run_id, reg);
  dds::apply_config(profile);
  // A secured run: the request goes out under the run's `swap` identity.
  const std::string secure_root = reg.is_object() ? reg.value("secure_dir", std::string()) : "";
  dds::Security sec;
  if (!secure_root.empty()) {
    sec = secure::security_of(secure_root, secure::kSwap);
    sec.check("the run's DDS Security files (registry 'secure_dir')");
  }
  auto part =
      dds::make_participant(dds::vendor_from_string(o.dds), static_cast<uint32_t>(domain), sec);
  auto r_reply = part->make_reader<dds::SwapReplySample>(scole::kTopicSwapReply, {true});
  auto w_req = part->make_writer<dds::SwapRequestSample>(scole::kTopicSwapRequest);
  const auto t0 = Clock::now();
  const auto limit =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout_s));
  nlohmann::json out{{"run_id", run_id}, {"to", o.to}, {"state", "no reply"},
                     {"step", -1},       {"from", ""}, {"reason", ""}};
  const dds::Source orchestrator =
      dds::Source::from_hex(reg.is_object() ? reg.value("orchestrator_id", std::string()) : "");
  if (!orchestrator_matched(*w_req, *r_reply, orchestrator, t0 + limit)) {
    out["reason"] = "the orchestrator of run '" + run_id + "' did not answer on DDS domain " +
                    std::to_string(domain);
    return out;
  }
  dds::SwapRequestSample req{
      run_id,
      std::to_string(::getpid()) + "-" +
          std::to_string(std::chrono::duration_cast<std::chrono::microseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count()),
      o.to, o.at_step, ""};
  const auto t_req = Clock::now();
  req.proof = request_proof(key, req);
  w_req->write(req);
  await_reply(o, key, req, *r_reply, t0, t_req, out);
  return out;
}

}  // namespace scole::distributed
