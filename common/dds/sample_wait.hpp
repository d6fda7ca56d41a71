// An optional capability of a reader (dynamic_cast a dds::Reader<T> to it): waiting until a
// number of samples are in, so that a node that needs several samples of one step (the
// actuators: a command from every controller instance) wakes once for all of them rather
// than once per sample. Cyclone DDS readers have it; the others do not (the caller then takes
// as the samples come). A hint only: what is taken, and when a step is complete, stays the
// caller's.
#pragma once

#include <chrono>
#include <cstddef>

namespace scole::dds {

class SampleWait {
 public:
  virtual ~SampleWait() = default;
  // Waits up to `timeout` until at least `count` samples came in since the previous call
  // (or, at the first call, are in the reader), not counting those taken before that call;
  // whether they did. The caller takes what is in right after.
  virtual bool wait_for_samples(std::size_t count, std::chrono::nanoseconds timeout) = 0;
};

}  // namespace scole::dds
