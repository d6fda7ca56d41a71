// dds_probe_peer: the other process of the multi-process DDS tests.
//
// Role "read": creates a Probe reader, waits until it has matched one writer, prints
// "READY" on stdout, takes --count samples and checks each against make_probe_sample(), then
// prints "OK <count>" (exit 0 after "DONE" or EOF on stdin) or "FAIL <reason>" (exit 1).
// The reader stays until told: a reader that leaves right after taking its last samples has
// not acknowledged them yet, and a Fast DDS writer then waits for those acknowledgements
// until the reader's participant lease expires (10 s with Cyclone).
// Role "write": creates a Probe writer, waits until it has matched one reader and reads
// "GO" on stdin (the reader's own ready signal, relayed by the test), writes --count samples,
// waits for their acknowledgement and prints "OK <count>".
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "common/dds/config.hpp"
#include "common/dds/transport.hpp"
#include "tests/common/dds/probe_pattern.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::chrono::seconds kTimeout{20};

struct Options {
  std::string role;
  std::string vendor;
  std::uint32_t domain_id = 0;
  std::string topic;
  std::string run_id;
  std::int64_t count = 100;
  std::size_t values = 600;
  std::string dds_profile = "loopback";
};

int fail(const std::string& reason) {
  std::cout << "FAIL " << reason << std::endl;
  return 1;
}

int run_reader(scole::dds::Participant& participant, const Options& o) {
  auto reader = participant.make_reader<scole::dds::ProbeSample>(o.topic);
  if (!reader->wait_for_writers(1, kTimeout)) {
    return fail("reader never matched a writer");
  }
  std::cout << "READY" << std::endl;

  std::vector<scole::dds::ProbeSample> received;
  const auto deadline = Clock::now() + kTimeout;
  while (received.size() < static_cast<std::size_t>(o.count) && Clock::now() < deadline) {
    reader->take(received, deadline - Clock::now());
  }
  if (received.size() != static_cast<std::size_t>(o.count)) {
    return fail("received " + std::to_string(received.size()) + " of " + std::to_string(o.count));
  }
  for (std::int64_t k = 0; k < o.count; ++k) {
    const auto& got = received[static_cast<std::size_t>(k)];
    if (got.step != k) {
      return fail("out of order: index " + std::to_string(k) + " has step " +
                  std::to_string(got.step));
    }
    if (got != scole::dds::test::make_probe_sample(o.run_id, k, o.values)) {
      return fail("payload differs at step " + std::to_string(k));
    }
  }
  std::cout << "OK " << received.size() << std::endl;
  for (std::string line; std::getline(std::cin, line) && line != "DONE";) {
  }
  return 0;
}

int run_writer(scole::dds::Participant& participant, const Options& o) {
  auto writer = participant.make_writer<scole::dds::ProbeSample>(o.topic);
  if (!writer->wait_for_readers(1, kTimeout)) {
    return fail("writer never matched a reader");
  }
  std::cout << "MATCHED" << std::endl;
  std::string go;
  if (!std::getline(std::cin, go) || go != "GO") {
    return fail("expected GO on stdin");
  }
  for (std::int64_t k = 0; k < o.count; ++k) {
    writer->write(scole::dds::test::make_probe_sample(o.run_id, k, o.values));
  }
  if (!writer->wait_for_acknowledgments(kTimeout)) {
    return fail("samples not acknowledged");
  }
  std::cout << "OK " << o.count << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Probe reader or writer process for the multi-process DDS tests"};
  app.add_option("--role", o.role, "read or write")
      ->required()
      ->check(CLI::IsMember({"read", "write"}));
  app.add_option("--vendor", o.vendor, "cyclone or fastdds")->required();
  app.add_option("--domain", o.domain_id, "DDS domain id")->required();
  app.add_option("--topic", o.topic, "topic name")->required();
  app.add_option("--run-id", o.run_id, "run_id key of every sample")->required();
  app.add_option("--count", o.count, "number of samples");
  app.add_option("--values", o.values, "doubles per sample");
  app.add_option("--dds-profile", o.dds_profile,
                 "DDS configuration in config/ (SCOLE_CONFIG_DIR): loopback (default) or unicast");
  CLI11_PARSE(app, argc, argv);

  try {
    scole::dds::apply_config(o.dds_profile);
    auto participant =
        scole::dds::make_participant(scole::dds::vendor_from_string(o.vendor), o.domain_id);
    return o.role == "read" ? run_reader(*participant, o) : run_writer(*participant, o);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}
