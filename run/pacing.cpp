#include "run/pacing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace scole {

Pacer::Pacer(double factor, long long dt_ns) : factor_(factor), dt_ns_(dt_ns) {
  if (!(factor >= 0) || !std::isfinite(factor) || factor > 1e6)
    throw std::invalid_argument("--realtime " + std::to_string(factor) +
                                ": expected a factor > 0 (simulated seconds per wall second)");
}

Pacer::Clock::time_point Pacer::slot_start(long long k) const {
  const double ns = static_cast<double>(k) * static_cast<double>(dt_ns_) / factor_;
  return t0_ +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::nano>(ns));
}

long long Pacer::grantable(Clock::time_point now) const {
  if (now < t0_) return -1;
  const double ns = std::chrono::duration<double, std::nano>(now - t0_).count();
  // The last k with slot_start(k) <= now (rounding kept consistent with slot_start).
  long long k = static_cast<long long>(std::floor(ns * factor_ / static_cast<double>(dt_ns_)));
  while (slot_start(k + 1) <= now) ++k;
  while (k >= 0 && slot_start(k) > now) --k;
  return k;
}

void Pacer::completed(long long last_step, Clock::time_point now) {
  for (long long k = done_ + 1; k <= last_step; ++k) {
    const double late = std::chrono::duration<double>(now - slot_start(k + 1)).count();
    late_s_.push_back(late);
    if (late > 0) ++misses_;
  }
  done_ = std::max(done_, last_step);
}

nlohmann::json Pacer::summary() const {
  nlohmann::json j;
  j["factor"] = factor_;
  j["steps"] = late_s_.size();
  j["misses"] = misses_;
  if (late_s_.empty()) return j;
  std::vector<double> v = late_s_;
  std::sort(v.begin(), v.end());
  // Nearest rank: the smallest value with at least p of the steps at or below it.
  auto pct = [&v](double p) {
    const auto n = static_cast<double>(v.size());
    const auto i = static_cast<size_t>(std::max(0.0, std::ceil(p * n) - 1));
    return v[std::min(i, v.size() - 1)];
  };
  j["late_max_s"] = v.back();
  j["late_p50_s"] = pct(0.50);
  j["late_p90_s"] = pct(0.90);
  j["late_p99_s"] = pct(0.99);
  j["late_p999_s"] = pct(0.999);
  j["early_min_s"] = v.front();
  return j;
}

}  // namespace scole
