// Vendor-neutral DDS transport facade: the only DDS header application code includes.
//
// No vendor type appears here; Cyclone DDS and Fast DDS live behind these interfaces in
// scole_dds's .cpp files. Samples are plain C++ structs copied off the wire into owned storage.
//
// Topics and types (the catalogue is idl/scole.idl); the topic name is the caller's choice:
//   scole::Probe             ProbeSample             test and benchmark payload
//   scole::StepGrant         StepGrantSample         orchestrator -> every component
//   scole::Status            StatusSample            component -> orchestrator
//   scole::PlantState        PlantStateSample        plant -> sensors, recorder
//   scole::Measurement       MeasurementSample       sensors -> controller, recorder
//   scole::Command           CommandSample           controller -> actuators, recorder
//   scole::ManeuverCommand   ManeuverCommandSample   maneuver -> actuators
//   scole::ActuatorForce     ActuatorForceSample     actuators -> plant, recorder
//   scole::DesignModelSample DesignModelSampleData   plant -> controllers (durable)
//   scole::SwapRequest       SwapRequestSample       scole swap -> orchestrator
//   scole::SwapReply         SwapReplySample         orchestrator -> scole swap (durable)
//
// QoS of every endpoint made here: RELIABLE, KEEP_ALL history, VOLATILE durability; with
// EndpointQos::transient_local, TRANSIENT_LOCAL instead, the writer keeping KEEP_LAST 1
// (Cyclone's durability_service history depth 1) so a late-joining reader gets the last sample
// of each instance, the reader still KEEP_ALL (nothing received is overwritten before taken).
// A durable writer can drop a sample not yet acknowledged when it writes the next one on the
// same instance: use it where the next sample is written only after the last was consumed
// (the lock-stepped chain) or where only the latest matters (grants, status).
// With EndpointQos::depth, a volatile writer keeps KEEP_LAST depth instead of KEEP_ALL, and
// never waits for a reader: one stopped, dead or slow (an outsider) misses samples instead.
// A KEEP_ALL writer's write() blocks up to 5 s when its history is full of unacknowledged
// samples. Readers stay KEEP_ALL, and hold at most kReaderSamples samples not taken (below).
//
// Lifetime: a Participant may be destroyed before the writers and readers it made; each of
// them keeps the underlying vendor participant alive. Every entity is deleted by its
// destructor. Keep none in static storage (Fast DDS crashes on shutdown otherwise).
//
// Threads: one writer or reader is used by one thread at a time.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

// The sample structs (FooSample per IDL struct Foo, DesignModelSampleData for
// DesignModelSample), key_of(), fields() and SCOLE_DDS_SAMPLE_TYPES, generated from
// idl/scole.idl by idl/gen_samples.py.
#include "idl/samples.hpp"

namespace scole::dds {

enum class Vendor { Cyclone, FastDds, InProcess };

// "cyclone", "fastdds" or "inprocess".
std::string_view to_string(Vendor vendor);
// Parses "cyclone", "fastdds" or "inprocess"; throws std::invalid_argument naming the value
// otherwise.
Vendor vendor_from_string(std::string_view name);

// Bit-for-bit equality of two samples, member by member (fields(), generated): floating-point
// values compare by their bit patterns (the same NaN is equal to itself, 0.0 differs from
// -0.0), which is what "arrived exactly" means.
template <class T>
bool bit_equal(const T& a, const T& b);

// ProbeSample compares bit for bit (bit_equal).
bool operator==(const ProbeSample& a, const ProbeSample& b);
inline bool operator!=(const ProbeSample& a, const ProbeSample& b) { return !(a == b); }

// The most samples a reader holds that were not taken yet (its resource limits: max_samples,
// and max_samples_per_instance with Cyclone). A full reader drops nothing: the vendor holds
// further samples back until it has room (Cyclone 0.10: its delivery waits; Fast DDS: they are
// not acknowledged and come again), so a flood from an outsider costs memory only up to this
// many samples per reader, and slows the delivery of the others instead. A reader must be
// taken from regularly, or closed (Reader::close) once it is no longer read: a full Cyclone
// reader holds back every sample of its participant. More than a member's writer keeps for a
// grant window of up to 500 steps (history_depth). No limit on instances: a Cyclone reader
// would hold back every sample once full, and an outsider's instances never go while its
// writer lives (Fast DDS keeps its limit of 256, instance_limits, and a total of 256 x this:
// it accepts no less).
inline constexpr int kReaderSamples = 128;

struct EndpointQos {
  bool transient_local = false;  // durable for late joiners (KEEP_LAST 1)
  // A volatile writer's history: 0 keeps every sample until acknowledged (KEEP_ALL; write()
  // blocks while it is full); n > 0 keeps the last n per instance (KEEP_LAST n): write() never
  // waits for a reader, and a reader more than n samples behind loses the oldest. The node
  // runtime's outputs use a depth above what the grant window lets any member fall behind,
  // so only a reader outside the run (stopped, dead or slow) can miss a sample.
  int depth = 0;
  // A writer's liveliness lease (AUTOMATIC): its middleware asserts it while its process runs
  // (with Fast DDS, every quarter lease), so a reader states it lost (Reader::liveliness) at
  // most `lease` after the process died or was stopped, local or remote. Zero: no lease
  // (infinite, the vendors' default). A reader with a lease requests it: it matches only
  // writers that offer as much, and Fast DDS tracks a writer's liveliness only for such a
  // reader. Give readers of inputs none (they match any writer, an outsider's included, whose
  // samples are then refused and counted).
  std::chrono::nanoseconds lease{0};
  // A reader's bound on the samples it holds not taken (kReaderSamples unless a reader of
  // small samples that must never fill, the orchestrator's swap requests, asks for more).
  int samples = kReaderSamples;
};

// Who wrote a sample: the RTPS GUID prefix (12 bytes) of the writer's participant, the same
// in both vendors (a Cyclone reader sees a Fast DDS writer's prefix as Fast DDS states it).
// The in-process bus numbers its participants instead. All zero: unknown.
struct Source {
  std::array<std::uint8_t, 12> prefix{};
  bool operator==(const Source& o) const { return prefix == o.prefix; }
  bool operator!=(const Source& o) const { return prefix != o.prefix; }
  bool operator<(const Source& o) const { return prefix < o.prefix; }
  bool known() const { return *this != Source{}; }
  // 24 lowercase hex digits.
  std::string hex() const;
  // Parses hex(); an unknown Source for anything else.
  static Source from_hex(std::string_view s);
};

// The liveliness of a reader's matched writers (the vendor's liveliness-changed status):
// how many are alive and how many lost their lease, and the participant of the last whose
// liveliness changed (alive or lost). A writer deleted or unmatched is in neither count, but
// with Fast DDS one whose participant was dropped at its participant lease counts as lost
// (make_participant's lease) until it matches again.
struct WriterLiveliness {
  std::size_t alive = 0, not_alive = 0;
  Source last;
};

// A typed writer of one topic.
template <class T>
class Writer {
 public:
  virtual ~Writer() = default;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Throws std::runtime_error if the sample cannot be written (e.g. history full for 5 s).
  virtual void write(const T& sample) = 0;
  // Readers this writer has matched (the writer-side view of discovery).
  virtual std::size_t matched_readers() = 0;
  // Blocks until the writer has matched at least `count` readers or `timeout` passes.
  // Returns whether the count was reached. A writer-side match is not enough: samples written
  // before the reader has matched the writer are lost to a VOLATILE reader (seen: 20 of 100,
  // Fast DDS -> Cyclone). Wait here and for the reader's ready signal (its wait_for_writers).
  virtual bool wait_for_readers(std::size_t count, std::chrono::nanoseconds timeout) = 0;
  // The participant of each matched reader (the vendor's matched subscriptions), or nothing
  // when the transport cannot tell (the in-process bus, which no outsider reaches).
  virtual std::optional<std::vector<Source>> matched_sources() { return std::nullopt; }
  // Blocks until every matched reader acknowledged every sample written, or `timeout`.
  // Cyclone writers need ~100-200 ms after the last sample (their heartbeat interval).
  virtual bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) = 0;

 protected:
  Writer() = default;
};

// A typed reader of one topic.
template <class T>
class Reader {
 public:
  virtual ~Reader() = default;
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Waits up to `timeout` until at least one sample is available, then takes every available
  // sample and appends it to `out` in reception order. Returns the number appended (0 on
  // timeout); a zero timeout polls. Throws std::runtime_error on a vendor error.
  std::size_t take(std::vector<T>& out, std::chrono::nanoseconds timeout) {
    return take_from(out, nullptr, timeout);
  }
  // take(), and for each sample appended, its writer's participant appended to `from` (when
  // not null).
  virtual std::size_t take_from(std::vector<T>& out, std::vector<Source>* from,
                                std::chrono::nanoseconds timeout) = 0;
  // Writers this reader has matched (the reader-side view of discovery).
  virtual std::size_t matched_writers() = 0;
  // Blocks until the reader has matched at least `count` writers or `timeout` passes.
  // Keep a reader until its writers have their acknowledgements: one deleted right after
  // taking its last samples leaves a Fast DDS writer waiting for them until the reader's
  // participant lease (10 s with Cyclone) expires.
  virtual bool wait_for_writers(std::size_t count, std::chrono::nanoseconds timeout) = 0;
  // The participant of each matched writer, or nothing when the transport cannot tell (as
  // Writer::matched_sources).
  virtual std::optional<std::vector<Source>> matched_sources() { return std::nullopt; }
  // The liveliness of the matched writers now (the in-process bus: all alive, none lost).
  virtual WriterLiveliness liveliness() { return {matched_writers(), 0, {}}; }
  // Hands a taken sample back when it is used up: a reader that can (the in-process bus)
  // copies a later sample into its storage instead of allocating anew; the others drop it.
  virtual void give_back(T&&) {}
  // Deletes the vendor's reader (what it held goes with it) when it is no longer read, such as
  // a durable input taken once: a reader never taken from would fill up (kReaderSamples).
  // Afterwards take() gives nothing and no writer is matched. Fast DDS and the in-process bus
  // keep theirs (bounded by their limits; a full Fast DDS reader holds back no other reader's
  // samples).
  virtual void close() {}

 protected:
  Reader() = default;
};

// One DDS domain participant of one vendor. Create one per vendor and domain in a process.
class Participant {
 public:
  virtual ~Participant() = default;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  virtual Vendor vendor() const = 0;
  virtual std::uint32_t domain_id() const = 0;
  // This participant's identity, as a reader of its samples sees it (Reader::take_from).
  virtual Source id() const = 0;
  // Typed endpoints: make_writer<PlantStateSample>("scole/plant_state"), for every type of
  // SCOLE_DDS_SAMPLE_TYPES. Throw std::runtime_error if the vendor refuses to create the topic
  // or the endpoint.
  template <class T>
  std::unique_ptr<Writer<T>> make_writer(const std::string& topic, const EndpointQos& qos = {}) {
    auto w = new_writer(static_cast<const T*>(nullptr), topic, qos);
    note(written_, topic);
    return w;
  }
  template <class T>
  std::unique_ptr<Reader<T>> make_reader(const std::string& topic, const EndpointQos& qos = {}) {
    auto r = new_reader(static_cast<const T*>(nullptr), topic, qos);
    note(read_, topic);
    return r;
  }
  // The topics of the writers and of the readers made on this participant so far (what a
  // node's ports declared: the permissions of a member of a secured run).
  std::set<std::string> topics_written() const {
    std::lock_guard<std::mutex> lock(topics_mutex_);
    return written_;
  }
  std::set<std::string> topics_read() const {
    std::lock_guard<std::mutex> lock(topics_mutex_);
    return read_;
  }

 protected:
  Participant() = default;

#define SCOLE_DDS_DECLARE_ENDPOINTS(T)                                              \
  virtual std::unique_ptr<Writer<T>> new_writer(const T*, const std::string& topic, \
                                                const EndpointQos& qos) = 0;        \
  virtual std::unique_ptr<Reader<T>> new_reader(const T*, const std::string& topic, \
                                                const EndpointQos& qos) = 0;
  SCOLE_DDS_SAMPLE_TYPES(SCOLE_DDS_DECLARE_ENDPOINTS)
#undef SCOLE_DDS_DECLARE_ENDPOINTS

 private:
  void note(std::set<std::string>& topics, const std::string& topic) {
    std::lock_guard<std::mutex> lock(topics_mutex_);
    topics.insert(topic);
  }
  mutable std::mutex topics_mutex_;
  std::set<std::string> written_, read_;
};

// DDS Security of a participant: the builtin plugins of both vendors (PKI-DH authentication,
// Access-Permissions access control, AES-GCM-GMAC cryptography), from the files of one
// component's folder (what security/secure.hpp writes for each member of a run):
//   identity_ca.pem       the run's CA certificate (it signs every identity)
//   identity.pem          this participant's certificate for Cyclone, OU=cyclone..,CN=<member>
//   identity_fastdds.pem  the same key's for Fast DDS, OU=fastdds..,CN=<member> (secure.cpp,
//                         vendor_subject: a Cyclone participant must begin every handshake
//                         with a Fast DDS one)
//   identity_key.pem      its private key (ECDSA P-256)
//   permissions_ca.pem    the CA that signed the two documents below
//   governance.p7s        what is protected on the domain (S/MIME, signed)
//   permissions.p7s       what this participant may publish and subscribe to (S/MIME, signed;
//                         a grant for each of its two certificates)
// Every path absolute. All empty: no security (a plain participant).
struct Security {
  std::string identity_ca, identity_certificate, private_key;
  std::string permissions_ca, governance, permissions;
  std::string identity_certificate_fastdds;  // empty: identity_certificate
  bool enabled() const { return !identity_ca.empty(); }
  // The seven files of a component's folder `dir` (made absolute).
  static Security in_dir(const std::string& dir);
  // Throws std::invalid_argument "<option>: <file>: <why>" for the first of the seven that is
  // not a readable regular file (identity_certificate_fastdds only when named).
  void check(const std::string& option) const;
};

// Creates a participant in `domain_id` (0..230 with the default RTPS port mapping and 60
// participant indices; this project's tests use 150..199). Call apply_config() (dds/config.hpp)
// once before the first participant of the process. Throws std::runtime_error on failure.
// Vendor::InProcess: an in-memory bus per domain id shared by every participant of this
// process (no network, no config needed); see common/dds/inprocess_transport.cpp.
std::unique_ptr<Participant> make_participant(Vendor vendor, std::uint32_t domain_id);
// The same with DDS Security (`security.enabled()`; else a plain one), and with `lease` (when
// not zero) as the participant's lease: a remote participant that hears nothing from it for
// that long drops it, and its endpoints unmatch (the DDSI participant lease; Cyclone's
// participant liveliness QoS). Zero keeps the vendor's default (Cyclone 10 s, Fast DDS 20 s).
// A Fast DDS reader's liveliness (Reader::liveliness) needs it: Fast DDS 2.9 sees the writers
// of a participant lose their own lease only while no other participant's are alive, but
// drops a participant at its lease; give a process's participant the lease of its writers.
// The in-process bus has no lease. Throws std::runtime_error when the vendor refuses the
// files (a permissions document that does not grant the domain, a certificate the CA did not
// sign), std::invalid_argument for security on the in-process bus.
std::unique_ptr<Participant> make_participant(Vendor vendor, std::uint32_t domain_id,
                                              const Security& security,
                                              std::chrono::nanoseconds lease = {});

// What this process's Cyclone and Fast DDS endpoints did so far (the in-process bus is not
// counted): samples written, samples taken, and take() calls (polls included). For the
// per-step cost table of `scole bench`. Once time_io(true), also the CPU time the calling
// threads spent inside write() and take() (CLOCK_THREAD_CPUTIME_ID: a take's wait costs only
// its wake-up), in microseconds.
struct IoCounts {
  long long written = 0, taken = 0, take_calls = 0;
  double write_cpu_us = 0, take_cpu_us = 0;
};
IoCounts io_counts();
void time_io(bool on);
// The calling thread's CPU time so far, in microseconds.
double thread_cpu_us();
namespace detail {
void count_write();
void count_take(std::size_t samples);
// Adds the calling thread's CPU time from its construction to its end to the writes' (or the
// takes') sum, when time_io is on.
class IoSpan {
 public:
  enum Kind { Write, Take };
  explicit IoSpan(Kind kind);
  ~IoSpan();
  IoSpan(const IoSpan&) = delete;
  IoSpan& operator=(const IoSpan&) = delete;

 private:
  Kind kind_;
  double t0_ = -1;
};
}  // namespace detail

namespace detail {
template <class V>
bool bit_equal_member(const V& a, const V& b) {
  if constexpr (std::is_arithmetic_v<V>) {
    return std::memcmp(&a, &b, sizeof a) == 0;
  } else if constexpr (std::is_same_v<V, std::string>) {
    return a == b;
  } else if constexpr (std::is_arithmetic_v<typename V::value_type>) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof a[0]) == 0);
  } else {
    return a == b;  // std::vector<std::string>
  }
}
}  // namespace detail

template <class T>
bool bit_equal(const T& a, const T& b) {
  return std::apply(
      [&](const auto&... x) {
        return std::apply([&](const auto&... y) { return (detail::bit_equal_member(x, y) && ...); },
                          fields(b));
      },
      fields(a));
}

}  // namespace scole::dds
