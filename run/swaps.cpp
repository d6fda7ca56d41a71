#include "run/swaps.hpp"

#include <algorithm>

#include "common/proof/proof.hpp"

namespace scole::distributed {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::string reply_proof(const std::string& key, const dds::SwapReplySample& s) {
  return proof::make(key, {s.run_id, s.request_id, std::to_string(s.state), std::to_string(s.step),
                           s.from, s.to, s.reason});
}

std::string request_proof(const std::string& key, const dds::SwapRequestSample& r) {
  return proof::make(key, {r.run_id, r.request_id, r.to, std::to_string(r.at_step)});
}

bool request_proven(const std::string& key, const dds::SwapRequestSample& r) {
  return proof::same(request_proof(key, r), r.proof);
}

bool reply_proven(const std::string& key, const dds::SwapReplySample& s) {
  return proof::same(reply_proof(key, s), s.proof);
}

// A reply that cannot be written (the requester gone) must not stop the run.
void SwapDesk::send_reply(const dds::SwapReplySample& s) {
  try {
    w_reply_->write(s);
  } catch (const std::exception&) {
  }
}

dds::SwapReplySample SwapDesk::reply(const dds::SwapRequestSample& r, int state, long long step,
                                     const std::string& from, const std::string& to,
                                     const std::string& reason) {
  dds::SwapReplySample s{c_.run_id, r.request_id, state, step, from, to, reason, ""};
  s.proof = reply_proof(c_.key, s);
  send_reply(s);
  return s;
}

void SwapDesk::refuse(const dds::SwapRequestSample& r, const std::string& from,
                      const std::string& why) {
  reply(r, 0, -1, from, r.to, why);
  refused_.push_back({{"to", r.to}, {"at_step", r.at_step}, {"reason", why}});
}

nlohmann::json SwapDesk::unproven() const {
  return unproven_.empty() ? nlohmann::json::object() : nlohmann::json(unproven_);
}

void SwapDesk::poll(bool fallback_pending, long long recorded) {
  rqbuf_.clear();
  rqfrom_.clear();
  r_swap_->take_from(rqbuf_, &rqfrom_, 0ns);
  for (std::size_t i = 0; i < rqbuf_.size(); ++i) {
    const auto& r = rqbuf_[i];
    if (r.run_id != c_.run_id) continue;
    if (!request_proven(c_.key, r)) {
      const std::string who = rqfrom_[i].hex();
      ++unproven_[unproven_.count(who) || unproven_.size() < kMaxSources ? who : "others"];
    } else if (requests_.size() >= kMaxPending) {
      refuse(r, "", std::to_string(kMaxPending) + " requests wait already");
    } else {
      requests_.push_back(r);
    }
  }
  if (!live_ && !requests_.empty() && !fallback_pending) {
    auto r = requests_.front();
    requests_.pop_front();
    begin(r);
  }
  advance();
  for (auto it = awaiting_done_.begin(); it != awaiting_done_.end();)
    if (recorded > it->first) {  // ActuatorForce(step) is recorded: the new command applied
      it->second.state = 2;
      it->second.proof = reply_proof(c_.key, it->second);
      send_reply(it->second);
      it = awaiting_done_.erase(it);
    } else {
      ++it;
    }
}

// Why the request cannot be taken on now (empty: it can); sets e.from as the roster does.
std::string SwapDesk::why_not(const dds::SwapRequestSample& r, SwapEntry& e) const {
  std::string why = c_.roster.check(e);
  const int def = controller_index(c_.sc, r.to);
  if (why.empty() && !is_external(c_.sc.controllers[static_cast<size_t>(def)])) {
    try {
      for (const auto& inst : instances_of(c_.sc, def))
        make_instance_law(c_.setup.design, c_.sc, inst);
    } catch (const std::invalid_argument& ex) {
      why = ex.what();
    }
  }
  if (why.empty()) {
    // Processes of a controller swapped out earlier end at its retirement step: they cannot
    // come back; new ones start once they have gone.
    const auto ever = c_.roster.ever_active();
    if (std::find(ever.begin(), ever.end(), def) != ever.end())
      for (const auto& inst : instances_of(c_.sc, def))
        if (c_.members.index(inst.name) >= 0)
          why = "'" + r.to +
                "' is still retiring (its processes end at its swap step); ask "
                "again once they have";
  }
  return why;
}

// Starts handling a request: checks what can be checked now, starts missing processes.
void SwapDesk::begin(const dds::SwapRequestSample& r) {
  LiveSwap ls;
  ls.req = r;
  ls.e.to = r.to;
  ls.e.how = "live";
  const long long granted = c_.grants.granted();
  if (r.at_step >= 0 && r.at_step <= granted) {
    refuse(r, "",
           "step " + std::to_string(r.at_step) + " is already past (steps up to " +
               std::to_string(granted) + " are granted)");
    return;
  }
  ls.e.step = std::max<long long>(r.at_step, granted + 1);
  const std::string why = why_not(r, ls.e);
  if (!why.empty()) {
    refuse(r, ls.e.from, why);
    return;
  }
  for (const auto& inst : instances_of(c_.sc, controller_index(c_.sc, r.to))) {
    if (c_.members.index(inst.name) >= 0) continue;
    c_.members.list.push_back(controller_member(inst));
    c_.launcher.start(c_.members.list.back());
    ls.launched.push_back(c_.members.list.size() - 1);
  }
  ls.deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(c_.startup_timeout_s));
  live_ = ls;
}

// Ends the processes started for the live swap and refuses it.
void SwapDesk::give_up(const std::string& why) {
  for (size_t i : live_->launched) c_.members.end(c_.members.list[i], c_.procs);
  refuse(live_->req, live_->e.from, why);
  live_.reset();
}

// Schedules the swap once every process of the new controller is ready.
void SwapDesk::advance() {
  if (!live_) return;
  LiveSwap& ls = *live_;
  auto& list = c_.members.list;
  bool up = true;
  for (const auto& inst : instances_of(c_.sc, controller_index(c_.sc, ls.e.to))) {
    const int i = c_.members.index(inst.name);
    if (i < 0 || !c_.status.ready(list[static_cast<size_t>(i)])) up = false;
  }
  if (!up) {
    std::string dead;
    for (size_t i : ls.launched)
      if (!list[i].joined && !list[i].child.running) dead = list[i].name;
    if (dead.empty() && Clock::now() < ls.deadline) return;
    give_up(dead.empty() ? "'" + ls.e.to + "' did not come up in " +
                               std::to_string(c_.startup_timeout_s) + " s"
                         : "'" + dead + "' exited while starting");
    return;
  }
  // Every process is up and in shadow: the first step not granted yet (or the one asked).
  ls.e.step = std::max<long long>(ls.req.at_step, c_.grants.granted() + 1);
  ls.e.from.clear();
  const std::string why = c_.roster.check(ls.e);
  if (!why.empty()) {
    give_up(why);
    return;
  }
  c_.roster.add(ls.e);
  c_.grants.set_swaps(c_.roster);
  c_.grants.write();  // everyone knows before step e.step is granted
  awaiting_done_.emplace_back(ls.e.step, reply(ls.req, 1, ls.e.step, ls.e.from, ls.e.to, ""));
  live_.reset();
}

void SwapDesk::end_of_run() {
  if (live_) refuse(live_->req, live_->e.from, "the run ended");
  for (const auto& r : requests_) refuse(r, "", "the run ended");
  for (auto& [k, rep] : awaiting_done_) {
    rep.state = 0;
    rep.reason = "the run ended before step " + std::to_string(k);
    send_reply(rep);
  }
}

}  // namespace scole::distributed
