// Samples kept by step, in step order, whose storage is reused: when a step is dropped, its map
// node and the vectors and strings of its sample are kept and filled by a later step. A run in
// steady state allocates nothing here (the node runtime's inboxes and the recorder).
#pragma once

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace scole::lockstep {

template <class T>
class StepMap {
 public:
  bool has(long long k) const { return map_.count(k) != 0; }
  bool empty() const { return map_.empty(); }
  std::size_t size() const { return map_.size(); }
  // The lowest step held, or -1.
  long long first() const { return map_.empty() ? -1 : map_.begin()->first; }

  const T* find(long long k) const {
    auto it = map_.find(k);
    return it == map_.end() ? nullptr : &it->second;
  }
  const T& at(long long k) const {
    const T* s = find(k);
    if (!s) throw std::logic_error("StepMap: step " + std::to_string(k) + " not held");
    return *s;
  }

  // Keeps `s` as step k (which must not be held). `s` is left holding the storage of a dropped
  // sample, for the caller to hand back to where samples come from.
  void put(long long k, T& s) {
    if (spare_.empty()) {
      map_.emplace(k, std::move(s));
      return;
    }
    node_type n = std::move(spare_.back());
    spare_.pop_back();
    n.key() = k;
    std::swap(n.mapped(), s);
    map_.insert(std::move(n));
  }

  // Drops every step before k.
  void drop_before(long long k) {
    while (!map_.empty() && map_.begin()->first < k) keep_spare(map_.extract(map_.begin()));
  }
  void drop(long long k) {
    auto it = map_.find(k);
    if (it != map_.end()) keep_spare(map_.extract(it));
  }

  // Removes step k (which must be held) and every earlier one; step k's sample stays valid
  // until the next pop.
  const T& pop(long long k) {
    auto it = map_.find(k);
    if (it == map_.end())
      throw std::logic_error("StepMap::pop: step " + std::to_string(k) + " not held");
    drop_before(k);
    if (!current_.empty()) keep_spare(std::move(current_));
    current_ = map_.extract(k);
    return current_.mapped();
  }

 private:
  using node_type = typename std::map<long long, T>::node_type;
  static constexpr std::size_t kSpare = 8;  // nodes kept for reuse
  void keep_spare(node_type&& n) {
    if (spare_.size() < kSpare) spare_.push_back(std::move(n));
  }
  std::map<long long, T> map_;
  std::vector<node_type> spare_;
  node_type current_;
};

}  // namespace scole::lockstep
