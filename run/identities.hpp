// Which DDS participant each member of a run writes from, as the handshake established it
// (the participant of the Status that made the member ready; the in-process run knows its
// nodes' directly). The orchestrator's readers take a sample only from the member meant to
// write it; the grants carry this list so that every node does the same (lockstep::SourceGate).
#pragma once

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/dds/transport.hpp"
#include "common/lockstep/lockstep.hpp"

namespace scole::distributed {

class Identities {
 public:
  // `member` writes from `id` from now on (a restarted member from its new participant).
  void bind(const std::string& member, const dds::Source& id) {
    auto it = by_name_.find(member);
    if (it != by_name_.end() && it->second == id) return;
    if (it != by_name_.end()) by_source_.erase(it->second);
    by_name_[member] = id;
    by_source_[id] = member;
    ++version_;
  }
  const dds::Source* of(const std::string& member) const {
    auto it = by_name_.find(member);
    return it == by_name_.end() ? nullptr : &it->second;
  }
  // Whether `from` is `member`'s participant; when not, counts it against `from`.
  bool vet(const std::string& member, const dds::Source& from) {
    auto it = by_name_.find(member);
    if (it != by_name_.end() && it->second == from) return true;
    lockstep::count_refusal(rejected_by_, from);
    return false;
  }
  // Counts a sample of `from` refused for another reason (no proof).
  void refuse(const dds::Source& from) { lockstep::count_refusal(rejected_by_, from); }
  // The member `id` is bound to, or nullptr.
  const std::string* member_of(const dds::Source& id) const {
    auto it = by_source_.find(id);
    return it == by_source_.end() ? nullptr : &it->second;
  }
  // Changes with every bind.
  int version() const { return version_; }
  // Into a grant's member_name / member_id.
  void fill(std::vector<std::string>& names, std::vector<std::string>& ids) const {
    names.clear();
    ids.clear();
    for (const auto& [name, id] : by_name_) {
      names.push_back(name);
      ids.push_back(id.hex());
    }
  }
  // Samples the orchestrator's readers (status, record, measurements) refused, by source (at
  // most lockstep::kRefusalSources named).
  const std::map<dds::Source, long long>& rejected_by() const { return rejected_by_; }

 private:
  std::map<std::string, dds::Source> by_name_;
  std::map<dds::Source, std::string> by_source_;
  std::map<dds::Source, long long> rejected_by_;
  int version_ = 0;
};

// Waits until `reader` matched `count` writers of members (`member`: of that member only, or
// whose name starts with it when it ends in '*'), by the participants the handshake bound
// (an outsider's writer never counts); the plain count when the transport cannot list its
// matches. False after `timeout`.
template <class Reader>
bool wait_for_member_writers(Reader& reader, const Identities& ids, const std::string& member,
                             std::size_t count, std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto sources = reader.matched_sources();
    if (!sources)
      return reader.wait_for_writers(count, deadline - std::chrono::steady_clock::now());
    std::size_t n = 0;
    for (const auto& s : *sources) {
      const std::string* m = ids.member_of(s);
      if (m && (member.empty() || *m == member)) ++n;
    }
    if (n >= count) return true;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds(0)) return false;
    // Until the next match (or 10 ms: a bind changes the count too).
    reader.wait_for_writers(reader.matched_writers() + 1, std::min<std::chrono::nanoseconds>(
                                                              left, std::chrono::milliseconds(10)));
  }
}

}  // namespace scole::distributed
