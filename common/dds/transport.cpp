// Vendor-neutral parts of the transport facade.
#include "common/dds/transport.hpp"

#include <time.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/dds/config.hpp"
#include "common/dds/vendor_factories.hpp"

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
std::atomic<long long> g_write_ns{0}, g_take_ns{0};
std::atomic<bool> g_time_io{false};
}  // namespace

IoCounts io_counts() {
  return {g_written.load(std::memory_order_relaxed), g_taken.load(std::memory_order_relaxed),
          g_take_calls.load(std::memory_order_relaxed),
          1e-3 * static_cast<double>(g_write_ns.load(std::memory_order_relaxed)),
          1e-3 * static_cast<double>(g_take_ns.load(std::memory_order_relaxed))};
}

void time_io(bool on) { g_time_io.store(on, std::memory_order_relaxed); }

double thread_cpu_us() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
}

namespace detail {
IoSpan::IoSpan(Kind kind) : kind_(kind) {
  if (g_time_io.load(std::memory_order_relaxed)) t0_ = thread_cpu_us();
}
IoSpan::~IoSpan() {
  if (t0_ < 0) return;
  const auto ns = static_cast<long long>(1e3 * (thread_cpu_us() - t0_));
  (kind_ == Write ? g_write_ns : g_take_ns).fetch_add(ns, std::memory_order_relaxed);
}

void count_write() { g_written.fetch_add(1, std::memory_order_relaxed); }
void count_take(std::size_t samples) {
  g_take_calls.fetch_add(1, std::memory_order_relaxed);
  g_taken.fetch_add(static_cast<long long>(samples), std::memory_order_relaxed);
}
}  // namespace detail

std::string Source::hex() const {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  s.reserve(2 * prefix.size());
  for (std::uint8_t b : prefix) {
    s.push_back(kDigits[b >> 4]);
    s.push_back(kDigits[b & 15]);
  }
  return s;
}

Source Source::from_hex(std::string_view s) {
  Source out;
  if (s.size() != 2 * out.prefix.size()) return {};
  auto nibble = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < out.prefix.size(); ++i) {
    const int hi = nibble(s[2 * i]), lo = nibble(s[2 * i + 1]);
    if (hi < 0 || lo < 0) return {};
    out.prefix[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return out;
}

bool operator==(const ProbeSample& a, const ProbeSample& b) { return bit_equal(a, b); }

Security Security::in_dir(const std::string& dir) {
  const std::string d = std::filesystem::absolute(dir).lexically_normal().string() + "/";
  return {d + "identity_ca.pem",     d + "identity.pem",   d + "identity_key.pem",
          d + "permissions_ca.pem",  d + "governance.p7s", d + "permissions.p7s",
          d + "identity_fastdds.pem"};
}

void Security::check(const std::string& option) const {
  std::vector<const std::string*> files{&identity_ca,    &identity_certificate, &private_key,
                                        &permissions_ca, &governance,           &permissions};
  if (!identity_certificate_fastdds.empty()) files.push_back(&identity_certificate_fastdds);
  for (const std::string* f : files) {
    std::error_code ec;
    if (f->empty()) throw std::invalid_argument(option + ": a security file is not named");
    if (!std::filesystem::is_regular_file(*f, ec))
      throw std::invalid_argument(option + ": " + *f + ": not found (or not a regular file)");
    if (::access(f->c_str(), R_OK) != 0)
      throw std::invalid_argument(option + ": " + *f + ": not readable");
  }
}

std::unique_ptr<Participant> make_participant(Vendor vendor, std::uint32_t domain_id,
                                              const Security& security,
                                              std::chrono::nanoseconds lease) {
  switch (vendor) {
    case Vendor::Cyclone:
      return make_cyclone_participant(domain_id, security, lease);
    case Vendor::FastDds:
      load_fastdds_profiles();
      return make_fastdds_participant(domain_id, security, lease);
    case Vendor::InProcess:
      if (!security.enabled()) return make_inprocess_participant(domain_id);
      break;
  }
  throw std::invalid_argument("DDS Security: the in-process bus has no network to protect");
}

std::unique_ptr<Participant> make_participant(Vendor vendor, std::uint32_t domain_id) {
  switch (vendor) {
    case Vendor::Cyclone:
      return make_cyclone_participant(domain_id);
    case Vendor::FastDds:
      load_fastdds_profiles();
      return make_fastdds_participant(domain_id);
    case Vendor::InProcess:
      return make_inprocess_participant(domain_id);
  }
  throw std::invalid_argument("make_participant: unknown vendor");
}

}  // namespace scole::dds
