// Deterministic Probe payloads shared by the DDS tests and their helper process: both sides
// build the expected sample from (run_id, step, size) alone.
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "common/dds/transport.hpp"

namespace scole::dds::test {

// values[i] mixes ordinary numbers with the awkward bit patterns a serializer might alter:
// -0.0, the smallest subnormal, the largest double, infinity and a quiet NaN with payload.
inline ProbeSample make_probe_sample(const std::string& run_id, std::int64_t step,
                                     std::size_t size) {
  ProbeSample s;
  s.run_id = run_id;
  s.step = step;
  s.values.resize(size);
  for (std::size_t i = 0; i < size; ++i) {
    double v = 0.0;
    switch (i % 8) {
      case 0:
        v = -0.0;
        break;
      case 1:
        v = std::numeric_limits<double>::denorm_min();
        break;
      case 2:
        v = std::numeric_limits<double>::max();
        break;
      case 3:
        v = -std::numeric_limits<double>::infinity();
        break;
      case 4: {
        const std::uint64_t bits = 0x7ff8000000000000ULL | static_cast<std::uint64_t>(step + 1);
        std::memcpy(&v, &bits, sizeof v);
        break;
      }
      default:
        v = static_cast<double>(step) + static_cast<double>(i) / 7.0;  // not exact in binary
        break;
    }
    s.values[i] = v;
  }
  return s;
}

}  // namespace scole::dds::test
