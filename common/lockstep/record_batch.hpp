// Recorded outputs in batches. The recorder keeps the plant's states, the actuators' forces and
// the sensors' measurements of every step, but it is no link of the chain: a copy of every
// chain sample sent to it costs each hop a second send, and the recorder a take, every step
// (docs/performance.md). So a recorded output's samples also go into a RecordBatch of
// consecutive steps, written on scole/record/<topic> when it is full (the process option
// --record-batch, 8 steps by default) and whenever the node would wait: for a grant, or for an
// input that did not come within a poll, and at the end (done, failed, retired, an error). The
// recorder therefore lags the chain by at most a batch while the run goes, and has every
// sample a node computed before it waited, stalled or ended. What is recorded, and the digest,
// do not depend on the batch size (the batch only groups the same samples).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/dds/transport.hpp"
#include "common/lockstep/lockstep.hpp"

namespace scole::lockstep {

// The most samples a batch may carry (a larger count is a malformed batch).
inline constexpr std::int32_t kRecordBatchMax = 1024;
// The most doubles a batch of several samples holds (48 KiB): it goes in one UDP datagram.
// A Fast DDS 2.9 writer's batch of eight forces of the 144 actuators of a distributed
// maneuver (64.5 KB) never reached a Cyclone reader. A single sample larger than this goes
// alone, as it does on its chain topic.
inline constexpr std::size_t kRecordBatchDoubles = 6144;

// `n` as the steps of a recorded output's batch (--record-batch, 'record_batch' of a run's
// registry entry); std::invalid_argument naming `what` when out of 1..kRecordBatchMax.
inline int checked_record_batch(long long n, const std::string& what) {
  return static_cast<int>(checked_in_range(what, n, 1, kRecordBatchMax));
}

// The members of a recorded type after run_id and step, in the one order both directions use:
// io(s, f) calls f on each (a double, or a vector of doubles). `available`: whether T can be.
template <class T>
struct Recorded {
  static constexpr bool available = false;
};

template <>
struct Recorded<dds::PlantStateSample> {
  static constexpr bool available = true;
  template <class S, class F>
  static void io(S& s, F& f) {
    f(s.t_s);
    f(s.x);
    f(s.x_dot);
    f(s.x_ddot);
    f(s.u);
    f(s.u_dot);
    f(s.energy_total);
    f(s.energy_elastic);
    f(s.energy_mode);
  }
};

template <>
struct Recorded<dds::ActuatorForceSample> {
  static constexpr bool available = true;
  template <class S, class F>
  static void io(S& s, F& f) {
    f(s.dt_s);
    f(s.F_start);
    f(s.Fc);
    f(s.a);
    f(s.b);
    f(s.command_total);
    f(s.feedback);
    f(s.force_end);
  }
};

template <>
struct Recorded<dds::MeasurementSample> {
  static constexpr bool available = true;
  template <class S, class F>
  static void io(S& s, F& f) {
    f(s.values);
  }
};

namespace detail {
struct FlatOut {
  dds::RecordBatchSample& b;
  void operator()(const double& v) { b.data.push_back(v); }
  void operator()(const std::vector<double>& v) {
    b.sizes.push_back(static_cast<std::int32_t>(v.size()));
    b.data.insert(b.data.end(), v.begin(), v.end());
  }
};
struct FlatCount {
  std::size_t n = 0;
  void operator()(const double&) { ++n; }
  void operator()(const std::vector<double>& v) { n += v.size(); }
};
struct FlatIn {
  const dds::RecordBatchSample& b;
  std::size_t data = 0, sizes = 0;
  bool ok = true;
  void operator()(double& v) {
    if (data >= b.data.size()) {
      ok = false;
      return;
    }
    v = b.data[data++];
  }
  void operator()(std::vector<double>& v) {
    if (sizes >= b.sizes.size() || b.sizes[sizes] < 0 ||
        static_cast<std::size_t>(b.sizes[sizes]) > b.data.size() - data) {
      ok = false;
      return;
    }
    const auto n = static_cast<std::size_t>(b.sizes[sizes++]);
    const auto first = b.data.begin() + static_cast<std::ptrdiff_t>(data);
    v.assign(first, first + static_cast<std::ptrdiff_t>(n));
    data += n;
  }
};
}  // namespace detail

// Appends `s` to the batch `b` (its step must follow the batch's last one).
template <class T>
void append(dds::RecordBatchSample& b, const T& s) {
  if (b.count == 0) b.first_step = s.step;
  detail::FlatOut f{b};
  Recorded<T>::io(s, f);
  ++b.count;
}

// Every sample of a batch, in order: "" and `out` holding them (run_id and step set), or what
// is malformed (a count out of 1..kRecordBatchMax, a step out of range, a length that does not
// fit, data left over). A malformed batch gives no sample at all.
template <class T>
std::string unpack(const dds::RecordBatchSample& b, std::vector<T>& out) {
  if (b.count < 1 || b.count > kRecordBatchMax)
    return "batch of " + std::to_string(b.count) + " samples, expected 1.." +
           std::to_string(kRecordBatchMax);
  if (b.first_step < -1 || b.first_step > (std::int64_t{1} << 40))
    return "first step " + std::to_string(b.first_step) + " out of range";
  out.resize(static_cast<std::size_t>(b.count));
  detail::FlatIn f{b};
  for (std::int32_t i = 0; i < b.count && f.ok; ++i) {
    T& s = out[static_cast<std::size_t>(i)];
    s.run_id = b.run_id;
    s.step = b.first_step + i;
    Recorded<T>::io(s, f);
  }
  if (!f.ok) return "a sample's members do not fit the batch's data";
  if (f.data != b.data.size() || f.sizes != b.sizes.size())
    return "data left over after " + std::to_string(b.count) + " samples";
  return "";
}

// What the node runtime needs of a batch writer of any recorded type: its writer (its reader
// is the recorder's: one to match), its topic, and flush().
class AnyRecordOut {
 public:
  AnyRecordOut(std::unique_ptr<dds::Writer<dds::RecordBatchSample>> w, std::string topic)
      : w_(std::move(w)), topic_(std::move(topic)) {}
  virtual ~AnyRecordOut() = default;
  virtual void flush() = 0;
  dds::Writer<dds::RecordBatchSample>& writer() { return *w_; }
  const std::string& topic() const { return topic_; }
  std::size_t peers() const { return 1; }

 protected:
  std::unique_ptr<dds::Writer<dds::RecordBatchSample>> w_;

 private:
  std::string topic_;
};

// A recorded output's batch writer: add() each sample as it is written to the chain; flush()
// writes what is held (nothing when empty). A batch is written when it holds `max_count`
// samples, and before a sample that does not follow or would take it past
// kRecordBatchDoubles.
template <class T>
class RecordOut : public AnyRecordOut {
 public:
  RecordOut(std::unique_ptr<dds::Writer<dds::RecordBatchSample>> w, std::string topic,
            std::string run_id, int max_count)
      : AnyRecordOut(std::move(w), std::move(topic)), max_(max_count < 1 ? 1 : max_count) {
    b_.run_id = std::move(run_id);
  }
  void add(const T& s) {
    detail::FlatCount size;
    Recorded<T>::io(s, size);
    if (b_.count > 0 &&
        (s.step != b_.first_step + b_.count || b_.data.size() + size.n > kRecordBatchDoubles))
      flush();
    append(b_, s);
    if (b_.count >= max_) flush();
  }
  void flush() override {
    if (b_.count == 0) return;
    w_->write(b_);
    b_.count = 0;
    b_.sizes.clear();
    b_.data.clear();
  }
  std::int32_t held() const { return b_.count; }

 private:
  int max_;
  dds::RecordBatchSample b_;
};

}  // namespace scole::lockstep
