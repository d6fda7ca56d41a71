// Every sample type of the catalogue (SCOLE_DDS_SAMPLE_TYPES) crosses every vendor pairing
// field for field: each member gets a distinct value (doubles include -0.0, a subnormal, the
// largest double, -infinity and a NaN with payload), and what arrives must be bit-equal.
// One process, two participants; each pairing in its own domain (155..159), topics per type.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "common/dds/config.hpp"
#include "common/dds/transport.hpp"

namespace scole::dds {
namespace {

using namespace std::chrono_literals;

constexpr auto kDiscoveryTimeout = 20s;
constexpr auto kDataTimeout = 20s;
constexpr std::int64_t kSamples = 3;

double awkward_double(std::uint64_t i) {
  switch (i % 6) {
    case 0:
      return -0.0;
    case 1:
      return std::numeric_limits<double>::denorm_min();
    case 2:
      return std::numeric_limits<double>::max();
    case 3:
      return -std::numeric_limits<double>::infinity();
    case 4: {
      double v = 0;
      const std::uint64_t bits = 0x7ff8000000000000ULL | (i + 1);
      std::memcpy(&v, &bits, sizeof v);
      return v;
    }
    default:
      return static_cast<double>(i) / 7.0;
  }
}

template <class V>
void fill(V& v, std::uint64_t seed) {
  if constexpr (std::is_same_v<V, bool>) {
    v = seed % 2 == 1;
  } else if constexpr (std::is_floating_point_v<V>) {
    v = awkward_double(seed);
  } else if constexpr (std::is_integral_v<V>) {
    v = static_cast<V>(seed * 977 + 13) * (seed % 2 == 0 ? 1 : -1);
  } else if constexpr (std::is_same_v<V, std::string>) {
    v = "s" + std::to_string(seed) + "\xc3\xa9";  // one non-ASCII character (UTF-8)
  } else {
    v.resize(seed % 5 + 1);
    for (std::size_t i = 0; i < v.size(); ++i) fill(v[i], seed * 31 + i);
  }
}

// A sample of T whose every member differs from its neighbours' and from `step`'s other samples.
template <class T>
T make_sample(const std::string& run_id, std::int64_t step) {
  T s;
  std::uint64_t seed = static_cast<std::uint64_t>(step) * 1000;
  std::apply([&](auto&... f) { (fill(f, ++seed), ...); }, fields(s));
  std::get<0>(fields(s)) = run_id;  // every type's first key is run_id
  return s;
}

struct Pairing {
  Vendor writer;
  Vendor reader;
  std::uint32_t domain_id;
};

std::string pairing_name(const Pairing& p) {
  return std::string(to_string(p.writer)) + "_to_" + std::string(to_string(p.reader));
}
void PrintTo(const Pairing& p, std::ostream* os) { *os << pairing_name(p); }

// One type's writer and reader, made before any waits so discovery of all types overlaps.
template <class T>
struct Link {
  std::unique_ptr<Writer<T>> writer;
  std::unique_ptr<Reader<T>> reader;
};

template <class T>
Link<T> make_link(Participant& w, Participant& r, const std::string& topic) {
  Link<T> link;
  link.reader = r.make_reader<T>(topic);
  link.writer = w.make_writer<T>(topic);
  return link;
}

template <class T>
void check_link(Link<T>& link, const std::string& run_id, const char* type_name) {
  SCOPED_TRACE(type_name);
  ASSERT_TRUE(link.writer->wait_for_readers(1, kDiscoveryTimeout));
  ASSERT_TRUE(link.reader->wait_for_writers(1, kDiscoveryTimeout));
  for (std::int64_t k = 0; k < kSamples; ++k) link.writer->write(make_sample<T>(run_id, k));
  std::vector<T> got;
  const auto deadline = std::chrono::steady_clock::now() + kDataTimeout;
  while (got.size() < kSamples && std::chrono::steady_clock::now() < deadline) {
    link.reader->take(got, deadline - std::chrono::steady_clock::now());
  }
  EXPECT_TRUE(link.writer->wait_for_acknowledgments(10s));
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kSamples));
  // Samples of different instances (their second keys differ) may come in instance order
  // (Fast DDS): look each one up.
  for (std::int64_t k = 0; k < kSamples; ++k) {
    const T sent = make_sample<T>(run_id, k);
    EXPECT_TRUE(std::any_of(got.begin(), got.end(), [&](const T& s) { return bit_equal(s, sent); }))
        << "sample " << k << " did not arrive bit-equal";
  }
}

class SampleRoundtrip : public ::testing::TestWithParam<Pairing> {};

TEST_P(SampleRoundtrip, EveryTypeArrivesBitEqual) {
  const Pairing p = GetParam();
  apply_config("loopback");
  const std::string name = pairing_name(p) + "_" + std::to_string(::getpid());
  auto wp = make_participant(p.writer, p.domain_id);
  auto rp = make_participant(p.reader, p.domain_id);
#define SCOLE_TEST_LINK(T) auto link_##T = make_link<T>(*wp, *rp, "scole_test_" #T "_" + name);
  SCOLE_DDS_SAMPLE_TYPES(SCOLE_TEST_LINK)
#undef SCOLE_TEST_LINK
#define SCOLE_TEST_CHECK(T) check_link(link_##T, "run_" + name, #T);
  SCOLE_DDS_SAMPLE_TYPES(SCOLE_TEST_CHECK)
#undef SCOLE_TEST_CHECK
}

TEST(SampleValues, EveryMemberOfASampleIsSetAndBitEqualSeesAChange) {
  // The test above can only fail if make_sample sets members and bit_equal looks at them.
  auto a = make_sample<PlantStateSample>("r", 1);
  EXPECT_FALSE(a.x.empty());
  EXPECT_TRUE(bit_equal(a, make_sample<PlantStateSample>("r", 1)));
  auto b = a;
  b.energy_mode.back() = -b.energy_mode.back();
  EXPECT_FALSE(bit_equal(a, b));
  auto c = make_sample<StatusSample>("r", 1);
  auto d = c;
  d.ready = !d.ready;
  EXPECT_FALSE(bit_equal(c, d));
}

INSTANTIATE_TEST_SUITE_P(AllPairings, SampleRoundtrip,
                         ::testing::Values(Pairing{Vendor::Cyclone, Vendor::Cyclone, 155},
                                           Pairing{Vendor::FastDds, Vendor::FastDds, 156},
                                           Pairing{Vendor::Cyclone, Vendor::FastDds, 157},
                                           Pairing{Vendor::FastDds, Vendor::Cyclone, 158},
                                           Pairing{Vendor::InProcess, Vendor::InProcess, 159}),
                         [](const ::testing::TestParamInfo<Pairing>& info) {
                           return pairing_name(info.param);
                         });

}  // namespace
}  // namespace scole::dds
