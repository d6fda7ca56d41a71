// Grants and the record of a distributed run.
//
// Grants keeps the grant window: steps up to step_max are granted, extended once the record
// is half way into the window, with the roster's swaps, and the finish grant at the end.
// Record takes PlantState, ActuatorForce and shadow commands of this run, keeps the valid ones
// until their step is complete and feeds RecordComponent in step order: PlantState(k) with the
// ActuatorForce(k-1) that led to it. Shadow commands go to shadow.csv beside the feedback
// applied at the same step.
//
//   out  scole/grant           StepGrant       to every component
//   in   scole/plant_state     PlantState      recorded
//   in   scole/actuator_force  ActuatorForce   recorded
//   in   scole/shadow_command  Command         shadow commands, recorded in shadow.csv
#pragma once

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/transport.hpp"
#include "common/lockstep/step_map.hpp"
#include "nodes/topics.hpp"
#include "record/record.hpp"
#include "run/identities.hpp"
#include "scenario/roster.hpp"

namespace scole::distributed {

class Grants {
 public:
  // Grants steps 0 .. min(last, window - 1) (not written yet). Every grant written carries
  // the next sequence number and its proof under the run key `key` (lockstep::grant_proof).
  Grants(std::unique_ptr<dds::Writer<dds::StepGrantSample>> writer, const std::string& run_id,
         long long dt_ns, long long last, long long window, std::string key);
  long long granted() const { return grant_.step_max; }  // the last step granted
  bool wait_for_readers(size_t n, std::chrono::nanoseconds timeout) {
    return w_->wait_for_readers(n, timeout);
  }
  void set_swaps(const Roster& roster);  // the roster's swaps go with every grant
  // The members' participants go with every grant (not written yet); whether they changed.
  bool set_members(const Identities& ids);
  void write() { send(grant_); }
  // Before the first step is granted: the roster alone (step_max -1 grants nothing), so that
  // the members count only each other's endpoints towards their startup matches.
  void write_roster() {
    dds::StepGrantSample g = grant_;
    g.step_max = -1;
    send(g);
  }
  // Once the record is half way into the window: grants up to recorded + window, written.
  void follow(long long recorded);
  void finish() noexcept;  // the finish grant; a failed write is ignored
  // Waits (up to `timeout`) until every reader acknowledged the grants: a joined member,
  // which the orchestrator does not wait for, has its finish grant before the writer goes.
  bool acknowledged(std::chrono::nanoseconds timeout) noexcept;
  // Real-time pacing: grants no further than `allowed` (the last step whose wall-clock slot
  // has begun). limit() before the first write; follow_paced() as the record advances, written
  // whenever a further step may go. Whether it granted.
  void limit(long long allowed) { grant_.step_max = std::min<long long>(grant_.step_max, allowed); }
  bool follow_paced(long long recorded, long long allowed);
  long long last() const { return last_; }

 private:
  void send(dds::StepGrantSample& g);  // numbered, proven, written
  std::unique_ptr<dds::Writer<dds::StepGrantSample>> w_;
  std::string key_;
  long long seq_ = 0;
  dds::StepGrantSample grant_;
  long long last_, window_;
  int members_version_ = -1;
};

class Record {
 public:
  // r_state, r_force: the RecordBatches of the plant's states and the actuators' forces
  // (lockstep/record_batch.hpp).
  Record(std::unique_ptr<dds::Reader<dds::RecordBatchSample>> r_state,
         std::unique_ptr<dds::Reader<dds::RecordBatchSample>> r_force,
         std::unique_ptr<dds::Reader<dds::CommandSample>> r_shadow, const Scenario& sc,
         const RunSetup& setup, RecordComponent& recorder, std::string run_id, std::string out_dir,
         Identities& ids);
  // The recorder's readers matched: one plant, one actuators, `controllers` shadow writers.
  bool wait_for_writers(size_t controllers, std::chrono::nanoseconds timeout);
  void drain(std::chrono::nanoseconds timeout);  // takes what came, keeps the valid samples
  void record_complete();                        // records every complete step, in order
  void write_shadow(long long upto, const ActuatorStep* applied);
  void touch() { last_progress_ = std::chrono::steady_clock::now(); }  // progress, not a step

  long long plant_step() const { return P_; }       // the last PlantState taken (-1: none)
  long long force_step() const { return A_; }       // the last ActuatorForce taken
  long long recorded() const { return recorded_; }  // the last step recorded
  std::chrono::steady_clock::time_point last_progress() const { return last_progress_; }
  long long shadow_rows() const { return shadow_rows_; }
  RecordComponent& recorder() { return recorder_; }

 private:
  std::unique_ptr<dds::Reader<dds::RecordBatchSample>> r_state_;
  std::unique_ptr<dds::Reader<dds::RecordBatchSample>> r_force_;
  std::unique_ptr<dds::Reader<dds::CommandSample>> r_shadow_;
  Identities& ids_;  // a sample counts only from the member meant to write it
  // The members meant to write the recorded states and forces (nodes/topics.hpp).
  const std::string state_from_ = topic_writers().of(kTopicRecordPlantState);
  const std::string force_from_ = topic_writers().of(kTopicRecordActuatorForce);
  std::vector<dds::Source> from_;
  const Scenario& sc_;
  RecordComponent& recorder_;
  std::string run_id_, out_dir_;
  int dof_;
  int p_;
  long long P_ = -1, A_ = -1, recorded_ = -1;
  lockstep::StepMap<dds::PlantStateSample> states_;
  lockstep::StepMap<dds::ActuatorForceSample> forces_;
  std::vector<dds::RecordBatchSample> sbatch_, fbatch_;
  std::vector<dds::PlantStateSample> sbuf_;  // a batch's samples
  std::vector<dds::ActuatorForceSample> fbuf_;
  std::vector<dds::CommandSample> shbuf_;
  // Shadow commands, written beside the applied feedback of the same step once it is known.
  std::map<long long, std::vector<dds::CommandSample>> shadow_;
  std::unique_ptr<std::ofstream> shadow_csv_;
  long long shadow_rows_ = 0;
  std::map<std::string, ControllerInstance> instance_by_name_;
  PlantOutput x_;  // the step being recorded, kept from step to step
  ActuatorStep a_;
  std::chrono::steady_clock::time_point last_progress_ = std::chrono::steady_clock::now();
};

}  // namespace scole::distributed
