#include "run/grants.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/lockstep/lockstep.hpp"
#include "common/lockstep/record_batch.hpp"
#include "nodes/actuators/actuator_samples.hpp"
#include "nodes/plant/plant_samples.hpp"
#include "record/record.hpp"

namespace scole::distributed {

using namespace std::chrono_literals;

Grants::Grants(std::unique_ptr<dds::Writer<dds::StepGrantSample>> writer, const std::string& run_id,
               long long dt_ns, long long last, long long window, std::string key)
    : w_(std::move(writer)), key_(std::move(key)), last_(last), window_(window) {
  grant_.run_id = run_id;
  grant_.dt_ns = dt_ns;
  grant_.step_max = std::min(last, window - 1);
}

void Grants::send(dds::StepGrantSample& g) {
  g.seq = ++seq_;
  g.proof = lockstep::grant_proof(key_, g);
  w_->write(g);
}

void Grants::set_swaps(const Roster& roster) {
  grant_.swap_step.clear();
  grant_.swap_from.clear();
  grant_.swap_to.clear();
  for (const auto& e : roster.swaps()) {
    grant_.swap_step.push_back(e.step);
    grant_.swap_from.push_back(e.from);
    grant_.swap_to.push_back(e.to);
  }
}

bool Grants::set_members(const Identities& ids) {
  if (ids.version() == members_version_) return false;
  members_version_ = ids.version();
  ids.fill(grant_.member_name, grant_.member_id);
  return true;
}

void Grants::follow(long long recorded) {
  if (grant_.step_max < last_ && recorded + window_ / 2 >= grant_.step_max) {
    grant_.step_max = std::min(last_, recorded + window_);
    send(grant_);
  }
}

bool Grants::follow_paced(long long recorded, long long allowed) {
  const long long next = std::min<long long>({last_, recorded + window_, allowed});
  if (next <= grant_.step_max) return false;
  grant_.step_max = next;
  send(grant_);
  return true;
}

void Grants::finish() noexcept {
  grant_.finish = true;
  try {
    send(grant_);
  } catch (const std::exception&) {
  }
}

bool Grants::acknowledged(std::chrono::nanoseconds timeout) noexcept {
  try {
    return w_->wait_for_acknowledgments(timeout);
  } catch (const std::exception&) {
    return false;
  }
}

Record::Record(std::unique_ptr<dds::Reader<dds::RecordBatchSample>> r_state,
               std::unique_ptr<dds::Reader<dds::RecordBatchSample>> r_force,
               std::unique_ptr<dds::Reader<dds::CommandSample>> r_shadow, const Scenario& sc,
               const RunSetup& setup, RecordComponent& recorder, std::string run_id,
               std::string out_dir, Identities& ids)
    : r_state_(std::move(r_state)),
      r_force_(std::move(r_force)),
      r_shadow_(std::move(r_shadow)),
      ids_(ids),
      sc_(sc),
      recorder_(recorder),
      run_id_(std::move(run_id)),
      out_dir_(std::move(out_dir)),
      dof_(setup.fe.dof()),
      p_(static_cast<int>(setup.actuators.size())) {
  for (auto& inst : all_instances(sc)) instance_by_name_.emplace(inst.name, inst);
}

bool Record::wait_for_writers(size_t controllers, std::chrono::nanoseconds timeout) {
  // Counted by member: an outsider's writer on these topics does not stand in for one.
  return wait_for_member_writers(*r_state_, ids_, state_from_, 1, timeout) &&
         wait_for_member_writers(*r_force_, ids_, force_from_, 1, timeout) &&
         wait_for_member_writers(*r_shadow_, ids_, "", controllers, timeout);
}

void Record::drain(std::chrono::nanoseconds timeout) {
  const long long steps = sc_.steps, last = steps - 1;
  sbatch_.clear();
  fbatch_.clear();
  shbuf_.clear();
  // Only the plant's states, the actuators' forces and a controller's own shadow commands
  // count: any other writer's are dropped (Identities counts them).
  from_.clear();
  r_state_->take_from(sbatch_, &from_, timeout);
  for (std::size_t i = 0; i < sbatch_.size(); ++i)
    if (!ids_.vet(state_from_, from_[i])) sbatch_[i].run_id.clear();
  from_.clear();
  r_force_->take_from(fbatch_, &from_, 0ns);
  for (std::size_t i = 0; i < fbatch_.size(); ++i)
    if (!ids_.vet(force_from_, from_[i])) fbatch_[i].run_id.clear();
  from_.clear();
  r_shadow_->take_from(shbuf_, &from_, 0ns);
  for (std::size_t i = 0; i < shbuf_.size(); ++i)
    if (!ids_.vet(shbuf_[i].controller, from_[i])) shbuf_[i].run_id.clear();
  // A duplicate step keeps the first sample (as the node runtime's inboxes do); a malformed
  // batch gives nothing. The storage of every batch taken goes back to its reader.
  for (auto& b : sbatch_) {
    if (b.run_id == run_id_ && lockstep::unpack(b, sbuf_).empty())
      for (auto& s : sbuf_)
        if (s.step > recorded_ && s.step <= steps && !states_.has(s.step) &&
            check_plant_state(s, dof_).empty()) {
          P_ = std::max<long long>(P_, s.step);
          states_.put(s.step, s);
        }
    r_state_->give_back(std::move(b));
  }
  for (auto& b : fbatch_) {
    if (b.run_id == run_id_ && lockstep::unpack(b, fbuf_).empty())
      for (auto& f : fbuf_)
        if (f.step >= recorded_ && f.step <= last && !forces_.has(f.step) &&
            check_actuator_force(f, p_).empty()) {
          A_ = std::max<long long>(A_, f.step);
          forces_.put(f.step, f);
        }
    r_force_->give_back(std::move(b));
  }
  for (auto& c : shbuf_)
    if (c.run_id == run_id_ && c.step >= recorded_ && c.step <= last &&
        lockstep::all_finite(c.values))
      shadow_[c.step].push_back(std::move(c));
}

void Record::record_complete() {
  for (;;) {
    const long long k = recorded_ + 1;
    const dds::PlantStateSample* st = states_.find(k);
    if (!st) break;
    if (k == 0) {
      from_sample(*st, x_);
      recorder_.add(0, x_, nullptr);
    } else {
      const dds::ActuatorForceSample* fo = forces_.find(k - 1);
      if (!fo) break;
      from_sample(*fo, a_);
      from_sample(*st, x_);
      recorder_.add(k, x_, &a_);
      write_shadow(k - 1, &a_);
      forces_.drop(k - 1);
    }
    states_.drop(k);
    recorded_ = k;
    touch();
  }
}

namespace {
std::string g17(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return std::string(b);
}
}  // namespace

void Record::write_shadow(long long upto, const ActuatorStep* applied) {
  while (!shadow_.empty() && shadow_.begin()->first <= upto) {
    for (const auto& c : shadow_.begin()->second) {
      auto found = instance_by_name_.find(c.controller);
      if (found == instance_by_name_.end()) continue;  // not a controller of this scenario
      const ControllerInstance& inst = found->second;
      if (c.values.size() != inst.actuators.size() || out_dir_.empty()) continue;
      if (!shadow_csv_) {
        make_dirs(out_dir_);
        shadow_csv_ = std::make_unique<std::ofstream>(out_dir_ + "/shadow.csv");
        *shadow_csv_ << "step,t_s,controller,actuator,shadow_command_lbf_or_ftlb,"
                        "applied_feedback_lbf_or_ftlb\n";
      }
      for (size_t i = 0; i < inst.actuators.size(); ++i) {
        const int a = inst.actuators[i];
        const double fb_applied =
            applied && applied->step == c.step ? applied->feedback(a) : std::nan("");
        *shadow_csv_ << c.step << ',' << g17(static_cast<double>(c.step) * sc_.dt_s()) << ','
                     << c.controller << ',' << sc_.actuators[static_cast<size_t>(a)].name << ','
                     << g17(c.values[i]) << ',' << (std::isnan(fb_applied) ? "" : g17(fb_applied))
                     << '\n';
        ++shadow_rows_;
      }
    }
    shadow_.erase(shadow_.begin());
  }
  if (shadow_csv_ && !shadow_csv_->flush())
    throw OutputError("write failed: " + out_dir_ + "/shadow.csv; summary.json is not written");
}

}  // namespace scole::distributed
