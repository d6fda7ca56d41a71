// The lock-stepped participant every component process shares: the run's identity, the step
// grants, the status (membership and ready handshake) and an inbox per input topic that
// validates and orders samples by step. Knows DDS only through dds/transport.hpp and knows
// nothing of the physics.
//
//   in   scole/grant          StepGrantSample   orchestrator -> every component (KEEP_ALL)
//   out  scole/status         StatusSample      component -> orchestrator
//
// Grants are TRANSIENT_LOCAL (KEEP_LAST 1): each carries the whole state (highest step, the
// swap list, finish), so a component that joins late (a controller swapped in, a restarted
// one) needs only the latest.
//
// Protocol (orchestrator side in run/distributed.cpp):
//   1. a component creates every endpoint, writes Status{state = Starting} once the grant and
//      status endpoints matched (the orchestrator binds it and sends the roster in a grant of
//      step_max -1), waits for the writer-side and the reader-side match of each port by
//      members' endpoints (counts known from the wiring), then writes Status{ready = true};
//   2. the orchestrator, once every component is ready and its own endpoints are matched,
//      grants steps [0, W) and grants further as the record advances (grant ahead);
//   3. a component computes step k only when k is granted and every input of step k is in its
//      inbox; nothing depends on wall-clock time (time only bounds how long to wait before
//      giving up);
//   4. after its last step a component writes Status{state = Done, rejected}; it exits when it
//      reads a grant with finish = true (the orchestrator also ends it by PID).
//
// Proofs (common/proof/proof.hpp): every grant carries the orchestrator's proof under the run
// key, and a later sequence number than the last; a member takes no other (refused and counted
// by the participant that wrote it, in its Status's refusals), and none from a participant
// other than the orchestrator's when it knows it (--orchestrator, the registry entry's
// orchestrator_id). Every Status carries the member's proof under the run key, bound to its
// own participant and to the token it was started with. The run key reaches a member off the
// bus and out of its command line: a member the orchestrator starts reads it on its stdin
// (--key-file -), one that joins from the registry entry (--join) or from the key's 0600 file
// in the orchestrator's private registry (--key-file FILE).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/dds/transport.hpp"
#include "common/lockstep/step_map.hpp"

namespace scole::lockstep {

// The runtime's own topics (the run is isolated by its DDS domain; samples carry its run_id).
// The application's topics, and which member writes each, are the application's wiring
// (TopicWriters), given to every participant in its ProcessOptions.
inline constexpr const char* kTopicGrant = "scole/grant";
inline constexpr const char* kTopicStatus = "scole/status";
// Which member of a run is meant to write a topic's samples (its name in the run): the
// application's wiring, which the runtime only looks up. A rule whose topic ends in '*'
// matches every topic that begins with the rest. A topic no rule names has no such member
// (its samples name their writer themselves, or no member writes it): "".
struct TopicWriters {
  std::vector<std::pair<std::string, std::string>> rules;  // topic (or prefix*), member
  std::string of(const std::string& topic) const;
};
// The history depth of a member's volatile writers for a grant window of `window` steps: no
// member reader falls that far behind (it would stop the grants first), so KEEP_LAST of this
// depth loses nothing in the run and never waits for a reader outside it.
inline int history_depth(long long window) {
  return static_cast<int>(std::min<long long>(2 * window + 16, 100000));
}
// The history depth of a member's record-batch writers (record_batch.hpp): a batch the
// recorder has not received holds the record, and so the grants, back: at most W steps, so at
// most W batches, are written after it before the chain stops, and W + 16 keep it for its
// repair. Less than history_depth: a Cyclone writer keeps its last `depth` samples, and a
// batch is up to 48 KiB (fig6's plant: 55.6 MB with history_depth, measured).
inline int record_history_depth(long long window) {
  return static_cast<int>(std::min<long long>(window + 16, 100000));
}

// StatusSample::state codes.
// Waiting: the input of `step` has not come for kWaitReport (tells the orchestrator which
// step is missing when a run stalls).
enum State : std::int32_t {
  Starting = 0,
  Ready = 1,
  Running = 2,
  Done = 3,
  Failed = 4,
  Waiting = 5
};
inline constexpr std::chrono::milliseconds kWaitReport{500};

// Thrown out of a wait when the orchestrator has finished the run.
struct Finished {};
// Thrown by Participant::check_orchestrator: the orchestrator's grant writer lost its lease or
// unmatched. The run is over and nobody is left to tell: the process ends at once
// (node_main), its DDS entities undeleted.
struct OrchestratorGone : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What every component process is started with (the orchestrator's command line for it).
struct ProcessOptions {
  std::string component;      // plant, sensors, controller, maneuver, actuators
  std::string name;           // the component's name in the run (Status key); controllers:
                              // the controller instance (--instance), else = component
  std::string scenario_path;  // the scenario file every process builds its parts from
  std::string run_id;
  std::uint32_t domain = 0;
  dds::Vendor vendor = dds::Vendor::Cyclone;
  long long steps = -1;   // override of the scenario's step count (-1: the scenario's)
  double give_up_s = 60;  // a wait with no input at all for this long ends the process
  std::string dds_profile = "loopback";  // config/cyclonedds-<p>.xml, config/fastdds-<p>.xml
  std::string config_dir;       // where those are; empty: dds::config_dir() (--join: the run's)
  std::string data_dir;         // --join: the run's data directory (models), unless
                                // SCOLE_DATA_DIR is set
  long long grant_window = 64;  // the orchestrator's (sizes the writers' histories)
  // The steps a recorded output's batch to the recorder holds at most (record_batch.hpp).
  int record_batch = 8;
  // The liveliness lease of every writer of the process (dds::EndpointQos::lease): the
  // orchestrator states the member lost this long after it died or stopped; and the process
  // ends on its own when the orchestrator's grant writer loses its own lease (or unmatches).
  std::chrono::milliseconds lease{1000};
  // Given to a process started by the orchestrator, carried in its Status: the member it was
  // started for is ready when a Status with this token says so, whatever the process's pid
  // (a [[launch]] wrapper may fork). Empty: none (a joined member).
  std::string token;
  // Which member writes each input topic (the application's wiring; not on the command line:
  // the process's main gives it). Inputs of a topic it names take only that member's samples.
  TopicWriters writers;
  // The run key (--key-file FILE, or the registry entry's run_key with --join): grants are
  // taken only with the proof made with it, and every Status carries one. Required on DDS.
  std::string key;
  std::string key_file;      // where it was read from (passed on as --key-file)
  dds::Source orchestrator;  // --orchestrator ID (24 hex digits): the only participant whose
                             // grants are taken; unknown: any whose grants prove the key
  std::string secure_dir;    // --secure DIR: this participant's DDS Security files
                             // (dds::Security::in_dir); empty: none (--join: the run's
                             // secure/<instance>)
};
// The steps of a recorded output's batch: --record-batch, and at most a quarter of the grant
// window, so that the record (which the grants follow) keeps well up with the chain.
inline int record_batch_steps(const ProcessOptions& o) {
  return static_cast<int>(
      std::max<long long>(1, std::min<long long>(o.record_batch, o.grant_window / 4)));
}
// The lease's bounds (--lease-ms, 'run.lease_s'): long enough for the middleware to assert
// it under load, short enough to be a failure detector.
inline constexpr std::chrono::milliseconds kLeaseMin{100}, kLeaseMax{60000};
// The bounds of a member's --domain, --grant-window and --steps (and of a registry entry's
// domain, grant_window, steps). kMaxSteps is the scenario's bound (kMaxScenarioSteps,
// scenario/scenario.hpp; the orchestrator asserts they agree).
inline constexpr long long kMaxDomain = 230, kMaxGrantWindow = 1000000, kMaxSteps = 100000000;
// x when lo <= x <= hi; else std::invalid_argument "WHAT X: expected LO..HI" ("'key' = X: ..."
// when `what` is a registry entry's quoted key): the check of every bounded integer option.
long long checked_in_range(const std::string& what, long long x, long long lo, long long hi);
// --scenario PATH --run-id ID --domain N --dds cyclone|fastdds [--steps N] [--give-up-s S]
// [--dds-profile P] [--instance NAME] [--lease-ms MS] [--token T] [--secure DIR]
// [--grant-window N] [--record-batch N] [--key-file F] [--orchestrator ID]; or --join
// RUN_ID [--instance NAME] [...]: the run id, domain, vendor, profile, scenario and steps from
// the run's registry entry; throws std::invalid_argument naming a wrong or missing option.
ProcessOptions parse_process_options(const std::string& component, int argc, char** argv);
std::vector<std::string> process_arguments(const ProcessOptions& o);

// The run key in `path`: a file of the user's (opened O_NOFOLLOW) that no other user may read
// or write, holding 64 hex digits; "-": the first line of stdin (the orchestrator's pipe).
// Throws std::invalid_argument naming `what` and the file.
std::string read_key_file(const std::string& path, const std::string& what);
// The orchestrator's proof of a grant (every member but `proof`), under the run key.
std::string grant_proof(const std::string& key, const dds::StepGrantSample& g);
// A member's proof of its Status (every member but `proof`, the token it was started with and
// the participant `writer` that writes it), under the run key.
std::string status_proof(const std::string& key, const dds::StatusSample& s,
                         const std::string& token, const dds::Source& writer);

// One malloc arena for the whole process (unless MALLOC_ARENA_MAX says otherwise), called
// first thing in main, before any thread: the samples a DDS receive thread allocates and the
// main thread frees otherwise leave glibc's per-thread arenas growing under a flood (an
// outsider's 7000 Measurements/s took a controller from 33 to 57 MB; with one arena 33 MB,
// and no step slower: docs/security.md, "Floods").
void one_malloc_arena();

// True when every value is finite. A double is infinite or NaN exactly when its 11 exponent
// bits are all ones; adding one to the exponent field then carries into the sign bit. An OR of
// those sums over integers has no branch and no order, so it vectorizes (every input sample of
// every node is checked with it).
inline bool all_finite(const double* p, std::size_t n) {
  constexpr std::uint64_t kExponent = 0x7ff0000000000000ull, kOne = 1ull << 52;
  std::uint64_t any = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, p + i, sizeof bits);
    any |= (bits & kExponent) + kOne;
  }
  return (any >> 63) == 0;
}
inline bool all_finite(const std::vector<double>& v) { return all_finite(v.data(), v.size()); }
// "" when v holds n finite values, else what is wrong (naming `what`).
inline std::string check_values(const std::vector<double>& v, std::size_t n, const char* what) {
  if (v.size() != n)
    return std::string(what) + ": " + std::to_string(v.size()) + " values, expected " +
           std::to_string(n);
  if (!all_finite(v)) return std::string(what) + ": non-finite value";
  return "";
}

// Refusals are counted by the participant that wrote them, at most kRefusalSources of them
// named; the rest are counted together under the unknown Source (said "others"), so that a
// flood from many participants costs no memory.
inline constexpr std::size_t kRefusalSources = 64;
inline void count_refusal(std::map<dds::Source, long long>& by, const dds::Source& from,
                          long long n = 1) {
  auto it = by.find(from);
  if (it == by.end() && by.size() >= kRefusalSources) it = by.try_emplace(dds::Source{}).first;
  if (it == by.end()) it = by.try_emplace(from).first;
  it->second += n;
}

// Whether a sample comes from the member meant to write it (Participant::vet).
enum class Vetted { Member, Other, Unknown };

// One input of a node: samples kept by step until consumed (the node runtime polls it).
class InputPort {
 public:
  virtual ~InputPort() = default;
  // Takes what arrived (waiting up to `timeout` for the first sample); whether any did.
  virtual bool poll(std::chrono::nanoseconds timeout) = 0;
  virtual bool has(long long k) const = 0;
  virtual long long rejected() const = 0;
  // Of those, the ones a SourceGate refused, by the participant that wrote them.
  virtual std::map<dds::Source, long long> rejected_by() const { return {}; }
  virtual bool wait_for_writers(std::size_t count, std::chrono::nanoseconds timeout) = 0;
  // The participants of its matched writers; nothing when the transport cannot tell.
  virtual std::optional<std::vector<dds::Source>> writer_sources() { return std::nullopt; }
};

class Participant;

// Only the samples whose writer the run's roster names for them pass (the roster: every
// member's DDS participant, in each grant; Participant::vet). A sample from another member, or
// from a participant no member, is rejected (counted by source); one from a participant the
// roster does not name yet (a member that joined after the last grant read) waits, at most
// kParked of them, until a grant names it. None of them occupies a step. Without a
// Participant (unit tests), or before any grant named a member, every sample passes.
template <class T>
class SourceGate {
 public:
  static constexpr std::size_t kParked = 64;
  explicit SourceGate(const Participant* ls) : ls_(ls) {}
  // Takes from `r` (waiting up to `timeout` for the first sample); `writer(sample)` names the
  // member meant to write it; `accept(sample)` gets each that passes (and may swap its storage
  // with a spare one, which goes back to the reader). Whether anything came
  // in or was let through.
  template <class Writer, class Accept>
  bool poll(dds::Reader<T>& r, std::chrono::nanoseconds timeout, Writer writer, Accept accept);
  // Rejected so far, the samples waiting for their writer to be named included.
  long long rejected() const { return rejected_ + static_cast<long long>(parked_.size()); }
  std::map<dds::Source, long long> rejected_by() const {
    std::map<dds::Source, long long> n = rejected_by_;
    for (const auto& p : parked_) count_refusal(n, p.first);
    return n;
  }

 private:
  const Participant* ls_;
  std::vector<T> buf_;
  std::vector<dds::Source> from_;
  std::vector<std::pair<dds::Source, T>> parked_;
  int version_ = -1;
  long long rejected_ = 0;
  std::map<dds::Source, long long> rejected_by_;
};

// The samples of one input topic, kept by step until consumed. A sample is rejected (counted,
// never applied) when it is from another run, for a step already consumed or beyond the
// run, a duplicate of a pending step, or fails `validate` (NaN, wrong length: returns why).
template <class T>
class Inbox : public InputPort {
 public:
  using Validate = std::function<std::string(const T&)>;
  // `ls`, `writer`: take samples only from the member `writer` (SourceGate); none: any.
  Inbox(std::unique_ptr<dds::Reader<T>> reader, std::string run_id, long long last_step,
        Validate validate, const Participant* ls = nullptr, std::string writer = "")
      : reader_(std::move(reader)),
        run_id_(std::move(run_id)),
        last_(last_step),
        validate_(std::move(validate)),
        writer_(std::move(writer)),
        gate_(ls) {}

  dds::Reader<T>& reader() { return *reader_; }
  bool wait_for_writers(std::size_t n, std::chrono::nanoseconds t) override {
    return reader_->wait_for_writers(n, t);
  }
  std::optional<std::vector<dds::Source>> writer_sources() override {
    return reader_->matched_sources();
  }
  // Takes what arrived (waiting up to `timeout` for the first sample); returns whether any did.
  // The storage of every sample taken goes back to the reader (dds::Reader::give_back).
  bool poll(std::chrono::nanoseconds timeout) override {
    return gate_.poll(
        *reader_, timeout, [&](const T&) -> const std::string& { return writer_; },
        [&](T& s) {
          if (s.run_id != run_id_ || s.step < next_ || s.step > last_ || pending_.has(s.step) ||
              !validate_(s).empty()) {
            ++rejected_;
          } else {
            pending_.put(s.step, s);
          }
        });
  }
  bool has(long long k) const override { return pending_.has(k); }
  // The lowest pending step, or -1.
  long long first() const { return pending_.first(); }
  // Removes step k (which must be pending); every earlier step is now stale. The sample stays
  // valid until the next pop.
  const T& pop(long long k) {
    const T& s = pending_.pop(k);
    next_ = k + 1;
    return s;
  }
  long long rejected() const override { return rejected_ + gate_.rejected(); }
  std::map<dds::Source, long long> rejected_by() const override { return gate_.rejected_by(); }

 private:
  std::unique_ptr<dds::Reader<T>> reader_;
  std::string run_id_;
  long long last_;
  Validate validate_;
  std::string writer_;
  SourceGate<T> gate_;
  StepMap<T> pending_;
  long long next_ = 0;
  long long rejected_ = 0;
};

// One component's membership of a run: its participant, the grants it reads, the status it
// writes.
class Participant {
 public:
  explicit Participant(const ProcessOptions& o);
  // On a participant made already (the in-process bus).
  Participant(const ProcessOptions& o, std::unique_ptr<dds::Participant> p);
  dds::Participant& dds() { return *dds_; }
  const ProcessOptions& options() const { return o_; }
  // The member meant to write `topic` (ProcessOptions::writers); "" for none.
  std::string writer_of(const std::string& topic) const { return o_.writers.of(topic); }
  const std::string& run_id() const { return o_.run_id; }

  // Waits for the grant reader and the status writer to match the orchestrator; false on
  // timeout.
  bool wait_matched(std::chrono::nanoseconds timeout);
  // Writes the status (ready, state, step, rejected, text; `refused`: the input samples refused
  // as not the member's so far, by the participant that wrote them).
  void status(State state, long long step, long long rejected, const std::string& text = "",
              const std::map<dds::Source, long long>& refused = {});
  // Waits up to `timeout` for the orchestrator to acknowledge every status written: a process
  // that ends right after its last one deletes the writer, and a reliable sample not yet
  // acknowledged then may never arrive. False on timeout.
  bool status_delivered(std::chrono::nanoseconds timeout);
  // Reads grants (waiting up to `timeout`); throws Finished when the run is over.
  void poll_grants(std::chrono::nanoseconds timeout);
  long long granted() const { return granted_; }
  // The swap list of the latest grant (StepGrant swap_*), and a counter that changes with it.
  const dds::StepGrantSample& last_grant() const { return last_grant_; }
  int swaps_version() const { return swaps_version_; }

  // Waits for the finish grant (bounded by give_up_s).
  void await_finish();
  // Throws OrchestratorGone when the orchestrator is gone: its grant writer lost its
  // liveliness lease, or it was matched and is no longer (checked at most every 20 ms;
  // poll_grants calls it).
  void check_orchestrator();

  // Whether `from` is the participant the latest grant's roster names for `member` (with
  // `member` empty: for any member): Member; another member's: Other; none the roster names:
  // Unknown. Before any grant named a member (or with nobody to name them: unit
  // tests), Member.
  Vetted vet(const std::string& member, const dds::Source& from) const;
  // Changes whenever the roster does.
  int roster_version() const { return roster_version_; }
  // The grants refused (no proof, a replay, not from the orchestrator), by the participant
  // that wrote them; they go with every Status's refusals.
  const std::map<dds::Source, long long>& grants_refused() const { return grants_refused_; }
  // Of the matched endpoints' participants `sources`, how many the roster names for `member`
  // (empty: for any member), the orchestrator's counted too with `orchestrator`; none before
  // a grant named the members (an outsider's endpoint never counts). Nothing when the
  // transport cannot list its matches (`sources` empty: the in-process bus).
  std::optional<std::size_t> count_members(const std::optional<std::vector<dds::Source>>& sources,
                                           const std::string& member, bool orchestrator) const;

 private:
  ProcessOptions o_;
  std::unique_ptr<dds::Participant> dds_;
  std::unique_ptr<dds::Reader<dds::StepGrantSample>> grants_;
  std::unique_ptr<dds::Writer<dds::StatusSample>> status_;
  std::vector<dds::StepGrantSample> grant_buf_;
  std::vector<dds::Source> grant_from_;
  long long granted_ = -1;
  bool finished_ = false;
  dds::StepGrantSample last_grant_;
  int swaps_version_ = 0;
  std::map<std::string, dds::Source> roster_;   // member -> its participant
  std::map<dds::Source, std::string> members_;  // participant -> member
  int roster_version_ = 0;
  dds::Source orchestrator_;  // the participant whose grants this run's are
  bool orchestrator_matched_ = false, orchestrator_listed_ = false;
  long long grant_seq_ = 0;   // the last grant taken
  long long status_seq_ = 0;  // the last Status written
  std::map<dds::Source, long long> grants_refused_;
  bool take_grant(const dds::StepGrantSample& g, const dds::Source& from);
  std::chrono::steady_clock::time_point next_check_{};
};

template <class T>
template <class Writer, class Accept>
bool SourceGate<T>::poll(dds::Reader<T>& r, std::chrono::nanoseconds timeout, Writer writer,
                         Accept accept) {
  bool any = false;
  // Lets `s` through or rejects it; false when its writer is not named yet.
  auto vet = [&](T& s, const dds::Source& src) {
    const Vetted v = ls_ ? ls_->vet(writer(s), src) : Vetted::Member;
    if (v == Vetted::Unknown) return false;
    if (v == Vetted::Member) {
      accept(s);
      any = true;
    } else {
      ++rejected_;
      count_refusal(rejected_by_, src);
    }
    return true;
  };
  if (ls_ && !parked_.empty() && version_ != ls_->roster_version()) {
    version_ = ls_->roster_version();
    std::vector<std::pair<dds::Source, T>> kept;
    for (auto& p : parked_)
      if (!vet(p.second, p.first)) kept.push_back(std::move(p));
    parked_ = std::move(kept);
  }
  buf_.clear();
  from_.clear();
  if (r.take_from(buf_, &from_, any ? std::chrono::nanoseconds(0) : timeout) == 0) return any;
  for (std::size_t i = 0; i < buf_.size(); ++i) {
    if (vet(buf_[i], from_[i])) {
      r.give_back(std::move(buf_[i]));
      continue;
    }
    if (parked_.size() == kParked) {  // the oldest waited longest: it is the one rejected
      ++rejected_;
      count_refusal(rejected_by_, parked_.front().first);
      parked_.erase(parked_.begin());
    }
    parked_.emplace_back(from_[i], std::move(buf_[i]));
  }
  buf_.clear();
  return true;
}

// Takes the swap list of the latest grant into `roster` (anything with set(step, from, to))
// when it changed since `version`; returns whether it did.
template <class Roster>
bool follow_swaps(const Participant& ls, Roster& roster, int& version) {
  if (version == ls.swaps_version()) return false;
  version = ls.swaps_version();
  const auto& g = ls.last_grant();
  roster.set(g.swap_step, g.swap_from, g.swap_to);
  return true;
}

}  // namespace scole::lockstep
