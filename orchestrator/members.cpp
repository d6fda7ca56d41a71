#include "members.hpp"

#include "lockstep/lockstep.hpp"

namespace scole::distributed {

void StatusBoard::read(std::chrono::nanoseconds timeout) {
  buf_.clear();
  from_.clear();
  reader_->take_from(buf_, &from_, timeout);
  for (std::size_t i = 0; i < buf_.size(); ++i) {
    const dds::StatusSample& s = buf_[i];
    if (s.run_id != run_id_) continue;
    const int at = members_.index(s.component);
    const dds::Source* bound = ids_.of(s.component);
    if (at < 0) {
      ids_.vet(s.component, from_[i]);  // no such member: counted
      continue;
    }
    const Member& m = members_.list[static_cast<std::size_t>(at)];
    const bool own = bound != nullptr && *bound == from_[i];
    // The process started for the member (a restart too), or, joined, the first to report.
    const bool started = m.joined ? bound == nullptr : s.pid == m.child.pid;
    if (!own && !started) {
      ids_.vet(s.component, from_[i]);
      continue;
    }
    if (!own && s.state >= lockstep::Ready) ids_.bind(s.component, from_[i]);
    if (s.state == lockstep::Ready) law_names_[s.component] = s.text;
    status_[s.component] = s;
  }
}

const dds::StatusSample* StatusBoard::find(const std::string& component) const {
  auto it = status_.find(component);
  return it == status_.end() ? nullptr : &it->second;
}

bool StatusBoard::ready(const Member& m) const {
  const auto* s = find(m.name);
  if (!s || s->state < lockstep::Ready) return false;
  return m.joined || s->pid == m.child.pid;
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
