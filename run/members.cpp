#include "run/members.hpp"

#include <algorithm>

#include "common/lockstep/lockstep.hpp"
#include "common/proof/proof.hpp"

namespace scole::distributed {

void StatusBoard::read(std::chrono::nanoseconds timeout) {
  buf_.clear();
  from_.clear();
  reader_->take_from(buf_, &from_, timeout);
  // A joined controller may be up before the swap that makes it a member: its last Status
  // (TRANSIENT_LOCAL, sent once) waits here until then, from the first participant that sent
  // one for that name (at most kMaxPending names).
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (members_.index(it->first) < 0) {
      ++it;
      continue;
    }
    const auto [sample, from] = it->second;
    it = pending_.erase(it);
    consider(sample, from);
  }
  for (std::size_t i = 0; i < buf_.size(); ++i)
    if (buf_[i].run_id == run_id_ && refusals_well_formed(buf_[i])) consider(buf_[i], from_[i]);
}

// A Status's refusals name one count for each participant, none negative; a Status that does
// not is malformed and is not taken (the summary adds these counts up).
bool StatusBoard::refusals_well_formed(const dds::StatusSample& s) {
  if (s.refused_from.size() != s.refused_count.size()) return false;
  for (const long long n : s.refused_count)
    if (n < 0) return false;
  return true;
}

// Whether `s`, from participant `from`, carries the proof made with the run key, `token` and
// `from`, and is later than the last proven one from `from` (a replay proves nothing).
bool StatusBoard::proven(const dds::StatusSample& s, const std::string& token,
                         const dds::Source& from) {
  if (!proof::same(lockstep::status_proof(key_, s, token, from), s.proof)) return false;
  auto [it, fresh] = seq_.try_emplace(from, s.seq);
  if (!fresh && s.seq <= it->second) return false;
  it->second = s.seq;
  return true;
}

void StatusBoard::consider(const dds::StatusSample& s, const dds::Source& from) {
  const int at = members_.index(s.component);
  const dds::Source* bound = ids_.of(s.component);
  if (at < 0) {
    // A process that has ended (Done, Failed) is nobody's future member.
    if (s.state == lockstep::Done || s.state == lockstep::Failed) {
      pending_.erase(s.component);
      ids_.vet(s.component, from);
      return;
    }
    // A controller joining before the swap that makes it a member: proven as a joined one.
    auto it = pending_.find(s.component);
    const bool joining = proof::same(lockstep::status_proof(key_, s, "", from), s.proof);
    if (joining && it == pending_.end() && pending_.size() < kMaxPending)
      pending_.emplace(s.component, std::make_pair(s, from));
    else if (joining && it != pending_.end() && it->second.second == from)
      it->second.first = s;
    else if (bound == nullptr || *bound != from)
      ids_.refuse(from);  // no such member: counted
    return;
  }
  const Member& m = members_.list[static_cast<std::size_t>(at)];
  const std::string token = m.joined ? std::string() : m.child.token;
  if ((!m.joined && token.empty()) || !proven(s, token, from)) {
    ids_.refuse(from);
    return;
  }
  const bool own = bound != nullptr && *bound == from;
  // Bound from its first proven Status (Starting), and never bound again but to a process
  // started anew for it (a new token): the roster names it before it counts matches.
  const auto had = token_.find(s.component);
  const bool rebind =
      bound == nullptr || (!m.joined && (had == token_.end() || had->second != token));
  if (!own && !rebind) {
    ids_.refuse(from);
    return;
  }
  if (!own) ids_.bind(s.component, from);
  token_[s.component] = token;
  if (s.state == lockstep::Ready) law_names_[s.component] = s.text;
  status_[s.component] = s;
}

void StatusBoard::forget(const std::string& member) {
  if (const dds::Source* id = ids_.of(member)) handled_.insert(*id);
  matched_.erase(member);
}

const dds::StatusSample* StatusBoard::find(const std::string& component) const {
  auto it = status_.find(component);
  return it == status_.end() ? nullptr : &it->second;
}

const dds::StatusSample* StatusBoard::of_started(const Member& m) const {
  const auto* s = find(m.name);
  if (s == nullptr || m.joined) return s;
  const auto t = token_.find(m.name);
  return t != token_.end() && !m.child.token.empty() && t->second == m.child.token ? s : nullptr;
}

bool StatusBoard::ready(const Member& m) const {
  const auto* s = of_started(m);
  return s != nullptr && s->state >= lockstep::Ready;
}

std::string StatusBoard::lease_lost() {
  // Not alive: Cyclone's writer lease; with Fast DDS, the participant dropped at its lease.
  // One that said Done or Failed is ending (a retiring controller): its exit tells how.
  auto ending = [&](const Member& m) {
    const auto* st = find(m.name);
    return st != nullptr && (st->state == lockstep::Done || st->state == lockstep::Failed);
  };
  const dds::WriterLiveliness l = reader_->liveliness();
  if (l.not_alive > 0)
    for (const auto& m : members_.list) {
      const dds::Source* id = m.gone ? nullptr : ids_.of(m.name);
      if (id != nullptr && *id == l.last && !handled_.count(*id) && !ending(m)) return m.name;
    }
  // A member's writers unmatched: its participant's lease expired (a remote participant is
  // ended at its lease: the processes' participants have the writers' lease), or it ended.
  // A process started here that ends deletes its writers first: Faults::check_leases gives
  // its exit a tenth of the lease to be found by waitpid.
  const auto sources = reader_->matched_sources();
  if (!sources) return "";
  for (const auto& m : members_.list) {
    const dds::Source* id = m.gone ? nullptr : ids_.of(m.name);
    if (id == nullptr || handled_.count(*id) || ending(m)) continue;
    const bool matched = std::find(sources->begin(), sources->end(), *id) != sources->end();
    auto seen = matched_.find(m.name);
    if (matched) {
      matched_[m.name] = *id;
    } else if (seen != matched_.end() && seen->second == *id) {
      return m.name;  // was matched from this participant, is no longer
    }
  }
  return "";
}

bool StatusBoard::waiting(const std::string& component, long long k) const {
  const auto* s = find(component);
  return s && s->state == lockstep::Waiting && s->step == k;
}

bool StatusBoard::done(const std::string& component) const {
  const auto* s = find(component);
  return s && s->state == lockstep::Done;
}

int Members::index(const std::string& name) const {
  for (size_t i = 0; i < list.size(); ++i)
    if (list[i].name == name && !list[i].gone) return static_cast<int>(i);
  return -1;
}

void Members::end(Member& m, Processes& procs) {
  if (!m.joined) procs.kill(m.child);
  if (!m.joined) finished.push_back(m.child);
  m.gone = true;
}

}  // namespace scole::distributed
