// Swaps asked for while a distributed run goes on (scole swap), one at a time: a request is
// checked (the step not granted yet, the roster, the controller buildable, not still
// retiring), the target's processes are started, and once all are ready in shadow the swap
// is scheduled at the first step not granted yet (or the one asked), added to the roster and
// granted with it. Replies: refused (with the reason), scheduled (step), done once the new
// command is applied.
//
//   in   scole/swap_request    SwapRequest     from scole swap
//   out  scole/swap_reply      SwapReply       refused, scheduled (step), done
//
// Only a request that proves it comes from the run's owner is taken on: its proof is made
// with the run's swap key (common/proof/proof.hpp), which is in the run's registry entry. Any
// other is dropped and counted by the participant that wrote it (at most kMaxSources of
// them; the rest together), never kept; every reply carries the orchestrator's proof. At
// most kMaxPending proven requests wait their turn; one more is refused.
#pragma once

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/dds/transport.hpp"
#include "run/grants.hpp"
#include "run/launch.hpp"
#include "run/members.hpp"
#include "scenario/roster.hpp"

namespace scole::distributed {

// The proofs of a swap request (by `scole swap`) and of a reply (by the orchestrator) under
// the run's swap key, and their checks.
std::string request_proof(const std::string& key, const dds::SwapRequestSample& r);
bool request_proven(const std::string& key, const dds::SwapRequestSample& r);
std::string reply_proof(const std::string& key, const dds::SwapReplySample& s);
bool reply_proven(const std::string& key, const dds::SwapReplySample& s);

// What a swap needs of the run.
struct SwapContext {
  const Scenario& sc;
  const RunSetup& setup;
  Roster& roster;
  Members& members;
  const StatusBoard& status;
  const Launcher& launcher;
  Processes& procs;
  Grants& grants;
  std::string run_id;
  double startup_timeout_s;  // a swapped-in controller must be ready in this time
  std::string key;           // the run's swap key (64 hex digits)
};

class SwapDesk {
 public:
  SwapDesk(SwapContext ctx, std::unique_ptr<dds::Reader<dds::SwapRequestSample>> r_swap,
           std::unique_ptr<dds::Writer<dds::SwapReplySample>> w_reply)
      : c_(std::move(ctx)), r_swap_(std::move(r_swap)), w_reply_(std::move(w_reply)) {}
  // Takes new requests, begins the next one (none while a fallback is pending), schedules a
  // swap whose target is up, and says done for takeovers the record has passed.
  void poll(bool fallback_pending, long long recorded);
  // Refuses every request still open: the run ended.
  void end_of_run();
  const nlohmann::json& refused() const { return refused_; }
  // The requests dropped without a valid proof, by the participant that wrote them (GUID
  // prefix; "others" past kMaxSources).
  nlohmann::json unproven() const;
  static constexpr std::size_t kMaxSources = 64, kMaxPending = 64;

 private:
  struct LiveSwap {
    dds::SwapRequestSample req;
    SwapEntry e;
    std::vector<size_t> launched;  // members started for it
    std::chrono::steady_clock::time_point deadline{};
  };
  void send_reply(const dds::SwapReplySample& s);
  dds::SwapReplySample reply(const dds::SwapRequestSample& r, int state, long long step,
                             const std::string& from, const std::string& to,
                             const std::string& reason);
  void refuse(const dds::SwapRequestSample& r, const std::string& from, const std::string& why);
  std::string why_not(const dds::SwapRequestSample& r, SwapEntry& e) const;
  void begin(const dds::SwapRequestSample& r);
  void advance();
  void give_up(const std::string& why);

  SwapContext c_;
  std::unique_ptr<dds::Reader<dds::SwapRequestSample>> r_swap_;
  std::unique_ptr<dds::Writer<dds::SwapReplySample>> w_reply_;
  std::deque<dds::SwapRequestSample> requests_;
  std::optional<LiveSwap> live_;
  std::vector<dds::SwapRequestSample> rqbuf_;
  std::vector<dds::Source> rqfrom_;
  std::map<std::string, long long> unproven_;
  std::vector<std::pair<long long, dds::SwapReplySample>> awaiting_done_;  // takeover step
  nlohmann::json refused_ = nlohmann::json::array();
};

}  // namespace scole::distributed
