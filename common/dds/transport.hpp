// Vendor-neutral DDS transport facade: the only DDS header application code includes.
//
// No vendor type appears here; Cyclone DDS and Fast DDS live behind these interfaces in
// scole_dds's .cpp files. Samples are plain C++ structs copied off the wire into owned storage.
//
// Topics and types (the catalogue is idl/scole.idl):
//   Probe  topic: any name the caller picks   type: scole::Probe   payload: ProbeSample
//
// QoS of every endpoint made here: RELIABLE, KEEP_ALL history, VOLATILE durability.
// A writer's write() blocks up to 5 s when its history is full of unacknowledged samples.
//
// Lifetime: a Participant may be destroyed before the writers and readers it made; each of
// them keeps the underlying vendor participant alive. Every entity is deleted by its
// destructor. Keep none in static storage (Fast DDS crashes on shutdown otherwise).
//
// Threads: one writer or reader is used by one thread at a time.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace scole::dds {

enum class Vendor { Cyclone, FastDds };

// "cyclone" or "fastdds".
std::string_view to_string(Vendor vendor);
// Parses "cyclone" or "fastdds"; throws std::invalid_argument naming the value otherwise.
Vendor vendor_from_string(std::string_view name);

// Mirror of scole::Probe.
struct ProbeSample {
  std::string run_id;          // key
  std::int64_t step = 0;       // [step] sequence number
  std::vector<double> values;  // [-] payload
};

// Bit-for-bit equality: values compare by their bit patterns (the same NaN is equal to
// itself, 0.0 differs from -0.0), which is what "arrived exactly" means.
bool operator==(const ProbeSample& a, const ProbeSample& b);
inline bool operator!=(const ProbeSample& a, const ProbeSample& b) { return !(a == b); }

class ProbeWriter {
 public:
  virtual ~ProbeWriter() = default;
  ProbeWriter(const ProbeWriter&) = delete;
  ProbeWriter& operator=(const ProbeWriter&) = delete;

  // Throws std::runtime_error if the sample cannot be written (e.g. history full for 5 s).
  virtual void write(const ProbeSample& sample) = 0;
  // Readers this writer has matched (the writer-side view of discovery).
  virtual std::size_t matched_readers() = 0;
  // Blocks until the writer has matched at least `count` readers or `timeout` passes.
  // Returns whether the count was reached. A writer-side match is not enough: samples written
  // before the reader has matched the writer are lost to a VOLATILE reader (seen: 20 of 100,
  // Fast DDS -> Cyclone). Wait here and for the reader's ready signal (its wait_for_writers).
  virtual bool wait_for_readers(std::size_t count, std::chrono::nanoseconds timeout) = 0;
  // Blocks until every matched reader acknowledged every sample written, or `timeout`.
  // Cyclone writers need ~100-200 ms after the last sample (their heartbeat interval).
  virtual bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) = 0;

 protected:
  ProbeWriter() = default;
};

class ProbeReader {
 public:
  virtual ~ProbeReader() = default;
  ProbeReader(const ProbeReader&) = delete;
  ProbeReader& operator=(const ProbeReader&) = delete;

  // Waits up to `timeout` until at least one sample is available, then takes every available
  // sample and appends it to `out` in reception order. Returns the number appended (0 on
  // timeout). Throws std::runtime_error on a vendor error.
  virtual std::size_t take(std::vector<ProbeSample>& out, std::chrono::nanoseconds timeout) = 0;
  // Writers this reader has matched (the reader-side view of discovery).
  virtual std::size_t matched_writers() = 0;
  // Blocks until the reader has matched at least `count` writers or `timeout` passes.
  // Keep a reader until its writers have their acknowledgements: one deleted right after
  // taking its last samples leaves a Fast DDS writer waiting for them until the reader's
  // participant lease (10 s with Cyclone) expires.
  virtual bool wait_for_writers(std::size_t count, std::chrono::nanoseconds timeout) = 0;

 protected:
  ProbeReader() = default;
};

// One DDS domain participant of one vendor. Create one per vendor and domain in a process.
class Participant {
 public:
  virtual ~Participant() = default;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  virtual Vendor vendor() const = 0;
  virtual std::uint32_t domain_id() const = 0;
  // Throws std::runtime_error if the vendor refuses to create the topic or the endpoint.
  virtual std::unique_ptr<ProbeWriter> make_probe_writer(const std::string& topic) = 0;
  virtual std::unique_ptr<ProbeReader> make_probe_reader(const std::string& topic) = 0;

 protected:
  Participant() = default;
};

// Creates a participant in `domain_id` (0..230 with the default RTPS port mapping and 60
// participant indices; this project's tests use 150..199). Call apply_config() (dds/config.hpp)
// once before the first participant of the process. Throws std::runtime_error on failure.
std::unique_ptr<Participant> make_participant(Vendor vendor, std::uint32_t domain_id);

}  // namespace scole::dds
