// Real-time pacing of the grants (scole run --realtime FACTOR): step k is granted no earlier
// than its wall-clock slot begins, t0 + k dt / FACTOR, and is due when the slot ends,
// t0 + (k + 1) dt / FACTOR. Step k is complete when the record holds the PlantState(k + 1) it
// produced; how late that is against the slot's end is kept for summary.json (max,
// percentiles, deadline misses). Only the grants' timing changes: no sample or decision
// depends on the clock, so the digest is the same paced or not.
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <vector>

namespace scole {

class Pacer {
 public:
  using Clock = std::chrono::steady_clock;
  // factor 0: no pacing; otherwise simulated seconds per wall second (> 0). Throws
  // std::invalid_argument naming the value otherwise.
  Pacer(double factor, long long dt_ns);
  bool enabled() const { return factor_ > 0; }
  void start(Clock::time_point t0) { t0_ = t0; }
  // The last step whose slot has begun at `now` (-1 before t0).
  long long grantable(Clock::time_point now) const;
  Clock::time_point slot_start(long long k) const;
  // Steps up to `last_step` completed at `now` (called as the record advances; steps already
  // counted are skipped).
  void completed(long long last_step, Clock::time_point now);
  long long misses() const { return misses_; }
  // {factor, steps, misses, late_max_s, late_p50_s, late_p90_s, late_p99_s, late_p999_s,
  // early_min_s}: lateness is completion minus the slot's end (negative: early).
  nlohmann::json summary() const;

 private:
  double factor_;
  long long dt_ns_;
  Clock::time_point t0_{};
  long long done_ = -1;  // the last step counted
  long long misses_ = 0;
  std::vector<double> late_s_;
};

}  // namespace scole
