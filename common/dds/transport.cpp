// Vendor-neutral parts of the transport facade.
#include "dds/transport.hpp"

#include <atomic>
#include <stdexcept>
#include <string>

#include "dds/vendor_factories.hpp"

namespace scole::dds {

std::string_view to_string(Vendor vendor) {
  switch (vendor) {
    case Vendor::Cyclone:
      return "cyclone";
    case Vendor::FastDds:
      return "fastdds";
    case Vendor::InProcess:
      return "inprocess";
  }
  return "unknown";
}

Vendor vendor_from_string(std::string_view name) {
  if (name == "cyclone") {
    return Vendor::Cyclone;
  }
  if (name == "fastdds") {
    return Vendor::FastDds;
  }
  if (name == "inprocess") {
    return Vendor::InProcess;
  }
  throw std::invalid_argument("DDS vendor: got '" + std::string(name) +
                              "', expected 'cyclone', 'fastdds' or 'inprocess'");
}

namespace {
std::atomic<long long> g_written{0}, g_taken{0}, g_take_calls{0};
}  // namespace

IoCounts io_counts() {
  return {g_written.load(std::memory_order_relaxed), g_taken.load(std::memory_order_relaxed),
          g_take_calls.load(std::memory_order_relaxed)};
}
namespace detail {
void count_write() { g_written.fetch_add(1, std::memory_order_relaxed); }
void count_take(std::size_t samples) {
  g_take_calls.fetch_add(1, std::memory_order_relaxed);
  g_taken.fetch_add(static_cast<long long>(samples), std::memory_order_relaxed);
}
}  // namespace detail

bool operator==(const ProbeSample& a, const ProbeSample& b) { return bit_equal(a, b); }

std::unique_ptr<Participant> make_participant(Vendor vendor, std::uint32_t domain_id) {
  switch (vendor) {
    case Vendor::Cyclone:
      return make_cyclone_participant(domain_id);
    case Vendor::FastDds:
      return make_fastdds_participant(domain_id);
    case Vendor::InProcess:
      return make_inprocess_participant(domain_id);
  }
  throw std::invalid_argument("make_participant: unknown vendor");
}

}  // namespace scole::dds
