// The members of a distributed run and what they last said on scole/status.
//
//   in   scole/status   Status   membership, ready, waiting, done, failure, rejected
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "common/dds/transport.hpp"
#include "run/identities.hpp"
#include "run/launch.hpp"
#include "scenario/roster.hpp"

namespace scole::distributed {

struct Members;

// The last Status of each component of this run, and the law each controller said it runs.
// A Status counts only with its proof (lockstep::status_proof): made with the run key, the
// token the process was started with (whatever its pid: a [[launch]] wrapper may fork; a
// joined member's is "") and the participant that wrote it, later than the last from that
// participant. A member's participant is the one whose first proven Status (Starting) came
// from the process started for it (a joined member: the first to prove the key); from then on
// only that participant's Status counts for it, until a process started anew for it (a
// restart, a new token) reports. Any other Status is refused, counted by its writer.
class StatusBoard {
 public:
  StatusBoard(std::unique_ptr<dds::Reader<dds::StatusSample>> reader, std::string run_id,
              std::string key, const Members& members, Identities& ids)
      : reader_(std::move(reader)),
        run_id_(std::move(run_id)),
        key_(std::move(key)),
        members_(members),
        ids_(ids) {}
  void read(std::chrono::nanoseconds timeout);
  const dds::StatusSample* find(const std::string& component) const;
  // The member's last Status, when it was sent by the process started for it now (not by its
  // predecessor); else nullptr.
  const dds::StatusSample* of_started(const Member& m) const;
  // Ready (or further) and sent by the process we started, not by its predecessor.
  bool ready(const Member& m) const;
  bool waiting(const std::string& component, long long k) const;
  bool done(const std::string& component) const;
  // The member whose Status writer (the participant bound to it) lost its liveliness lease:
  // not alive by the vendor's liveliness-changed status (the last writer whose liveliness
  // changed; with Fast DDS, whose participant was dropped at its lease), or matched and then
  // unmatched (a participant whose lease expired is ended with its endpoints; also a process
  // that ends deletes its writers); "" when none.
  std::string lease_lost();
  // The member's participant now is no news to lease_lost (its loss was handled).
  void forget(const std::string& member);
  const std::map<std::string, dds::StatusSample>& all() const { return status_; }
  const std::map<std::string, std::string>& law_names() const { return law_names_; }

 private:
  std::unique_ptr<dds::Reader<dds::StatusSample>> reader_;
  std::string run_id_, key_;
  std::map<std::string, std::string> law_names_;  // instance -> its law (Ready text)
  std::map<std::string, dds::StatusSample> status_;
  std::map<std::string, std::string> token_;  // member -> the token its last Status proved
  std::map<dds::Source, long long> seq_;      // participant -> its last proven Status
  bool proven(const dds::StatusSample& s, const std::string& token, const dds::Source& from);
  std::vector<dds::StatusSample> buf_;
  std::vector<dds::Source> from_;
  // Status of names that are not members (yet), by name: the sample and who sent it.
  static constexpr std::size_t kMaxPending = 64;
  std::map<std::string, std::pair<dds::StatusSample, dds::Source>> pending_;
  void consider(const dds::StatusSample& s, const dds::Source& from);
  static bool refusals_well_formed(const dds::StatusSample& s);
  const Members& members_;
  Identities& ids_;
  std::map<std::string, dds::Source>
      matched_;                    // member -> its Status writer's participant, once matched
  std::set<dds::Source> handled_;  // participants whose loss was stated
};

// The members (plant, sensors, maneuver, actuators, then controllers in the order started) and
// the processes replaced or retired, for the summary.
struct Members {
  std::vector<Member> list;
  std::vector<Child> finished;

  // The member of that name still expected, or -1.
  int index(const std::string& name) const;
  // Ends a member: killed by PID if it still runs, no longer expected.
  void end(Member& m, Processes& procs);
  // Still needed by the last step (a standby or shadow controller is not).
  static bool needed(const Member& m, const Roster& roster, long long last) {
    return !m.gone && !(m.controller && !roster.active(m.inst.def, last));
  }
};

}  // namespace scole::distributed
