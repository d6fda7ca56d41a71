#include "run/faults.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <vector>

#include "common/lockstep/lockstep.hpp"
#include "nodes/components.hpp"
#include "nodes/topics.hpp"

namespace scole::distributed {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

Faults::Faults(FaultContext ctx)
    : c_(ctx),
      deadline_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(ctx.step_deadline_s))) {}

void Faults::fail(const std::string& component, long long step, const std::string& cause) {
  if (failure_.is_null()) failure_ = {{"component", component}, {"step", step}, {"cause", cause}};
}

bool Faults::holding() const {
  if (fallback_) return true;
  for (const auto& m : c_.members.list)
    if (!m.gone && m.restart_pending) return true;
  return false;
}

void Faults::check_reports() {
  c_.status.read(0ns);
  for (const auto& m : c_.members.list) {
    if (m.gone) continue;
    const auto* s = c_.status.of_started(m);
    if (s && s->state == lockstep::Failed) fail(m.name, s->step, s->text);
  }
  // Restarted controllers back, or not in time.
  for (auto& m : c_.members.list)
    if (!m.gone && m.restart_pending) {
      if (c_.status.ready(m)) {
        m.restart_pending = false;
        c_.record.touch();
      } else if (Clock::now() > m.restart_deadline) {
        fail(
            m.name, c_.record.plant_step(),
            "restarted, but not ready in " + std::to_string(c_.sc.faults.restart_timeout_s) + " s");
      }
    }
  advance_fallback();
}

// Fallback: once the chain is held at the step the dead controller did not command (the
// actuators wait for it, their force of the step before is recorded), the standby takes
// over from exactly that step.
void Faults::advance_fallback() {
  if (!fallback_ || !failure_.is_null()) return;
  const long long Q = c_.record.force_step() + 1;
  if (c_.record.recorded() == Q && c_.status.waiting(topic_writers().of(kTopicActuatorForce), Q) &&
      Clock::now() - fallback_->since > 300ms) {
    SwapEntry e{Q, fallback_->from, c_.sc.faults.fallback, "fallback"};
    const std::string why = c_.roster.check(e);
    if (!why.empty()) {
      fail(fallback_->from, Q, "fallback to '" + c_.sc.faults.fallback + "' impossible: " + why);
    } else {
      c_.roster.add(e);
      c_.grants.set_swaps(c_.roster);
      c_.grants.write();
      c_.record.touch();
    }
    fallback_.reset();
  } else if (Clock::now() - fallback_->since > std::chrono::seconds(30)) {
    fail(fallback_->from, c_.record.plant_step(),
         "fallback: the chain did not come to rest at a step boundary");
  }
}

void Faults::check_deaths() {
  for (auto& m : c_.members.list) {
    if (m.gone || m.joined || !m.child.running || c_.procs.reap(m.child)) continue;
    if (lost(m, exit_cause(m.child), false)) break;
  }
}

void Faults::check_leases() {
  const std::string name = c_.status.lease_lost();
  if (name.empty()) {
    lost_since_.clear();
    return;
  }
  const int at = c_.members.index(name);
  if (at < 0) return;
  Member& m = c_.members.list[static_cast<std::size_t>(at)];
  // A local process whose writers went because it is ending: its exit (waitpid) says how,
  // if it comes within a tenth of the lease.
  if (!m.joined && m.child.running) {
    const auto since = lost_since_.emplace(name, Clock::now()).first->second;
    if (!c_.procs.reap(m.child)) {
      lost_since_.erase(name);
      lost(m, exit_cause(m.child), false);
      return;
    }
    if (Clock::now() - since < c_.launcher.lease() / 10) return;
  }
  lost_since_.erase(name);
  const long long lease_ms = c_.launcher.lease().count();
  std::string cause =
      "lease expired: no liveliness from its participant in " + std::to_string(lease_ms) + " ms";
  if (!m.joined && m.child.running) {
    c_.procs.kill(m.child);  // stopped or hung: it is ended here, as if it had died
    cause += " (stopped or unresponsive; killed)";
  }
  lost(m, cause, true);
}

// A member died or lost its lease (`lease`): by the fault policy for a controller, else the
// run fails. Whether the run failed.
bool Faults::lost(Member& m, const std::string& cause, bool lease) {
  c_.status.forget(m.name);  // its participant's lease is no news from now on
  // A controller with no step left to drive (retired by a swap, or a shadow) ends, however.
  const long long k0 = std::max<long long>(c_.record.recorded(), 0);
  if (m.controller && !c_.roster.active_from(m.inst.def, k0)) {
    controller_ended(m, cause);
    return !failure_.is_null();
  }
  if (m.controller && !m.joined &&
      (c_.sc.faults.controller != ControllerFaultPolicy::Abort ||
       (!lease && WIFEXITED(m.child.status)))) {
    controller_ended(m, cause);
    return !failure_.is_null();
  }
  // The others run on into the step the dead one cannot deliver: take what they (and
  // it, before dying) wrote. One step is in flight at a time: PlantState(P) is out, so
  // sensors, controllers and actuators work on step P and the plant on P + 1. The maneuver
  // process runs ahead of the chain (up to the grant), so the chain could go on through the
  // commands it wrote; its death is stated at once all the same, at P, as any other's.
  // What was in flight comes within a wait or two (the survivors write what they hold for
  // the record once their input has not come for a few ms: lockstep/record_batch.hpp); once
  // a wait after the first brings nothing, nothing more will (at most 5 waits of 20 ms).
  for (int i = 0; i < 5; ++i) {
    const long long P = c_.record.plant_step(), A = c_.record.force_step();
    c_.record.drain(20ms);
    if (i > 0 && c_.record.plant_step() == P && c_.record.force_step() == A) break;
  }
  // The failure step is stated against what the record holds: steps 0..K are recorded, so
  // the plant did not deliver PlantState(K + 1), any other member its output of step K (what
  // the dead one computed but had not yet sent to the recorder is lost with it).
  c_.record.record_complete();
  const long long K = c_.record.recorded();
  fail(m.name, component_kind(m.component).closes_loop ? K + 1 : K, cause);
  return true;
}

// A controller process ended: retired as planned, or a fault handled by the policy.
void Faults::controller_ended(Member& m, const std::string& cause) {
  const int def = m.inst.def;
  c_.status.read(0ns);
  const auto* st = c_.status.of_started(m);
  const bool said_done = st && st->state == lockstep::Done;
  const bool clean = WIFEXITED(m.child.status) && WEXITSTATUS(m.child.status) == 0;
  const long long k0 = std::max<long long>(c_.record.recorded(), 0);
  const bool active_now = c_.roster.active_from(def, k0);
  const bool retires = c_.roster.retires_after(def, k0);
  if ((clean && (said_done || retires)) || !active_now) {
    // Retired after a swap, or finished; or a shadow or standby ended (nothing depends on it).
    if (!m.joined) c_.members.finished.push_back(m.child);
    m.gone = true;
    return;
  }
  if (restart(m, cause) || fall_back(m, cause)) return;
  fail(m.name, c_.record.plant_step(), cause);
}

bool Faults::restart(Member& m, const std::string& cause) {
  const auto& f = c_.sc.faults;
  if (f.controller != ControllerFaultPolicy::Restart || m.joined || m.restarts >= f.max_restarts)
    return false;
  c_.members.finished.push_back(m.child);
  ++m.restarts;
  restarts_.push_back({{"component", m.name}, {"step", c_.record.plant_step()}, {"cause", cause}});
  c_.launcher.start(m);
  m.restart_pending = true;
  m.restart_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(f.restart_timeout_s));
  return true;
}

bool Faults::fall_back(Member& m, const std::string& cause) {
  const auto& sc = c_.sc;
  const auto& dead = sc.controllers[static_cast<size_t>(m.inst.def)];
  if (sc.faults.controller != ControllerFaultPolicy::Fallback || fallback_ ||
      dead.name == sc.faults.fallback)
    return false;
  const int fb = controller_index(sc, sc.faults.fallback);
  if (sc.controllers[static_cast<size_t>(fb)].actuators != dead.actuators) return false;
  c_.members.finished.push_back(m.child);
  m.gone = true;
  fallback_ = Fallback{dead.name, Clock::now()};
  restarts_.push_back({{"component", m.name},
                       {"step", c_.record.plant_step()},
                       {"cause", cause},
                       {"fallback", sc.faults.fallback}});
  return true;
}

// The members on the chain after the loop's closer (sensors, the controllers active at P,
// maneuver, actuators: the table's order) that are done with P report Waiting for P + 1; the
// first of them in the data flow that does not is the one that stalled. A member ahead of the
// chain (the maneuver) reports Waiting for the first step not yet granted: past P when it has
// written its output of P.
std::string Faults::stalled_in_chain(long long P) const {
  for (const auto& kind : component_kinds()) {
    if (kind.closes_loop) continue;
    for (const auto& m : c_.members.list) {
      if (m.gone || m.component != kind.name) continue;
      if (m.controller && !c_.roster.active(m.inst.def, P)) continue;
      if (kind.ahead_of_chain) {
        const auto* s = c_.status.find(m.name);
        if (!s || s->state != lockstep::Waiting || s->step <= P) return m.name;
      } else if (!c_.status.waiting(m.name, P + 1)) {
        return m.name;
      }
    }
  }
  return "";
}

void Faults::check_stall() {
  if (!failure_.is_null() || holding() || Clock::now() - c_.record.last_progress() <= deadline_)
    return;
  // Stalled: the step in flight is P (P + 1 for the plant once ActuatorForce(P) is in).
  // Take whatever is still in flight first, so the decision sees the last statuses.
  for (int i = 0; i < 3; ++i) c_.record.drain(20ms);
  c_.record.record_complete();
  c_.status.read(0ns);
  const long long steps = c_.sc.steps, P = c_.record.plant_step();
  std::string who;
  long long at = P;
  if (c_.record.recorded() == steps) {
    for (const auto& m : c_.members.list) {
      const auto* s = c_.status.find(m.name);
      if (Members::needed(m, c_.roster, steps - 1) &&
          (!s || s->state < lockstep::Done || s->state == lockstep::Waiting)) {
        who = m.name;
        break;
      }
    }
    at = steps;
  } else if (c_.record.force_step() >= P ||
             c_.status.waiting(topic_writers().of(kTopicMeasurement), P)) {
    // The plant is on P + 1, or it stopped while sending PlantState(P): the recorder has
    // it, the sensors still wait for it (a stopped writer cannot repair the delivery).
    who = topic_writers().of(kTopicPlantState);
    at = P + 1;
  } else {
    who = stalled_in_chain(P);
    if (who.empty()) who = topic_writers().of(kTopicPlantState);
  }
  if (who.empty()) who = "orchestrator";
  fail(who, at, "no step recorded in " + std::to_string(c_.step_deadline_s) + " s (stalled)");
}

}  // namespace scole::distributed
