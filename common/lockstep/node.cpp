#include "common/lockstep/node.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "common/dds/config.hpp"
#include "common/lockstep/cost.hpp"

namespace scole::lockstep {

namespace {
using Clock = std::chrono::steady_clock;
// The longest a wait for an input or a grant lasts before the runtime looks again (at the
// orchestrator's liveliness among others): a lost orchestrator is seen within this of its lease.
constexpr std::chrono::milliseconds kPoll{20};
// The longest a retiring node waits for the orchestrator to acknowledge its Done.
constexpr std::chrono::milliseconds kRetireFlush{500};
// An input that has not come within this: the node writes its recorded outputs' batches
// before it waits on (so a chain that stopped has its record up to where it stopped).
constexpr std::chrono::milliseconds kRecordIdle{5};
// How often the inputs a node does not wait on are taken from anyway: a reader holds at most
// dds::kReaderSamples, and a full one holds back every later sample of the participant (with
// Cyclone), the grants and the input waited on among them; an outsider's flood fills one fast.
constexpr std::chrono::milliseconds kDrainEvery{5};
}  // namespace

void Runner::drain_inputs(InputPort* waited) {
  const auto now = Clock::now();
  if (now < next_drain_) return;
  next_drain_ = now + kDrainEvery;
  for (InputPort* in : node_.inputs())
    if (in != waited) in->poll(std::chrono::nanoseconds(0));
}

long long Node::last_step() const { return options().steps - 1; }

bool Node::ready_for(long long k) {
  for (InputPort* in : required_)
    if (!in->has(k)) return false;
  return true;
}

InputPort* Node::blocking_input(long long k) {
  for (InputPort* in : required_)
    if (!in->has(k)) return in;
  return nullptr;
}

long long Node::rejected() const {
  long long n = 0;
  for (const InputPort* in : inputs_) n += in->rejected();
  return n;
}

std::map<dds::Source, long long> Node::rejected_by() const {
  std::map<dds::Source, long long> n;
  for (const InputPort* in : inputs_)
    for (const auto& [from, k] : in->rejected_by()) n[from] += k;
  return n;
}

void Node::add_input(std::unique_ptr<InputPort> port, const std::string& topic, std::size_t peers,
                     bool required) {
  inputs_.push_back(port.get());
  if (required) required_.push_back(port.get());
  input_entries_.push_back({std::move(port), topic, peers, required});
}

namespace {
// Waits until `members()` (the matched endpoints of the run's members) reaches `peers`,
// reading grants meanwhile (they name the members); when the transport cannot list its
// matches, for the plain count (`plain`). False at `deadline`.
template <class Members, class Plain>
bool await_members(Participant& ls, std::size_t peers, Members members, Plain plain,
                   Clock::time_point deadline) {
  for (;;) {
    const std::optional<std::size_t> n = members();
    if (!n) return plain(std::max<Clock::duration>(deadline - Clock::now(), Clock::duration{}));
    if (*n >= peers) return true;
    if (Clock::now() > deadline) return false;
    ls.poll_grants(std::chrono::milliseconds(20));
  }
}
}  // namespace

void Runner::start(std::chrono::nanoseconds timeout) {
  auto unmatched = [](const std::string& what) {
    return std::runtime_error("discovery: " + what + " not matched in " +
                              std::to_string(kMatchTimeout.count()) + " s");
  };
  const auto deadline = Clock::now() + timeout;
  Participant& ls = node_.participant();
  if (!ls.wait_matched(timeout)) throw unmatched("grant/status");
  // The orchestrator binds the member to this participant and names it in the grants.
  ls.status(Starting, -1, 0);
  for (auto& m : node_.matchers_)
    if (!await_members(
            ls, m->peers(), [&] { return m->members(ls); },
            [&](Clock::duration left) { return m->matched(left); }, deadline))
      throw unmatched(m->name());
  for (auto& in : node_.input_entries_) {
    const std::string writer = ls.writer_of(in.topic);
    if (!await_members(
            ls, in.peers,
            [&] { return ls.count_members(in.port->writer_sources(), writer, false); },
            [&](Clock::duration left) { return in.port->wait_for_writers(in.peers, left); },
            deadline))
      throw unmatched(in.topic);
  }
  node_.prepare();
  ls.status(Ready, -1, 0, node_.ready_text());
  k_ = node_.first_step();
  phase_ = Phase::Stepping;
  cost::begin();
}

void Runner::done(long long step, const std::string& text) {
  node_.flush_records();
  node_.participant().status(Done, step, node_.rejected(), text, node_.rejected_by());
  phase_ = Phase::Done;
}

bool Runner::compute_ready() {
  Participant& ls = node_.participant();
  bool any = false;
  while (phase_ == Phase::Stepping) {
    k_ = node_.adjust_step(k_);
    if (k_ > node_.last_step()) {
      done(k_);
      break;
    }
    if (ls.granted() < node_.grant_needed(k_) || !node_.ready_for(k_)) break;
    const Step r = [&] {
      const cost::Compute span;
      return node_.compute(k_);
    }();
    any = true;
    if (r == Step::Next) {
      ++k_;
    } else if (r == Step::Fail) {
      node_.flush_records();
      ls.status(Failed, node_.fail_step(), node_.rejected(), node_.fail_cause(),
                node_.rejected_by());
      phase_ = Phase::Done;
    } else {
      node_.flush_records();
      ls.status(Done, node_.fail_step(), node_.rejected(), node_.retire_reason(),
                node_.rejected_by());
      // It ends now: its Done must reach the orchestrator first, or its writers' going is
      // taken for a lost lease (bounded: the orchestrator may be gone).
      ls.status_delivered(kRetireFlush);
      phase_ = Phase::Finished;
    }
  }
  return any;
}

bool Runner::pump(std::chrono::nanoseconds timeout) {
  Participant& ls = node_.participant();
  try {
    if (phase_ == Phase::Done) {
      drain_inputs(nullptr);
      ls.poll_grants(timeout);
      return false;
    }
    if (phase_ != Phase::Stepping) return false;
    bool progress = compute_ready();
    if (phase_ != Phase::Stepping) return progress;
    bool got;
    if (ls.granted() < node_.grant_needed(k_)) {
      // The grants follow the record: what the node holds for it goes before it waits.
      node_.flush_records();
      drain_inputs(nullptr);
      const long long before = ls.granted();
      const int version = ls.swaps_version();
      ls.poll_grants(timeout);
      got = ls.granted() != before || ls.swaps_version() != version;
    } else {
      InputPort* in = node_.blocking_input(k_);
      drain_inputs(in);
      if (in != nullptr && timeout > kRecordIdle) {
        got = in->poll(kRecordIdle);
        if (!got) {
          node_.flush_records();
          got = in->poll(timeout - kRecordIdle);
        }
      } else {
        got = in != nullptr && in->poll(timeout);
      }
      if (!got) {
        const int version = ls.swaps_version(), members = ls.roster_version();
        ls.poll_grants(in != nullptr ? std::chrono::nanoseconds(0) : timeout);
        // A member named anew: its samples waiting in an inbox may go in now.
        got = ls.swaps_version() != version || ls.roster_version() != members;
      }
    }
    node_.on_grant();
    if (got) {
      compute_ready();
      progress = true;
    }
    return progress;
  } catch (const Finished&) {
    phase_ = Phase::Finished;
    return true;
  }
}

int Runner::run() {
  try {
    return run_until_finished();
  } catch (const std::exception& e) {
    try {
      node_.flush_records();
    } catch (const std::exception&) {
    }
    try {
      node_.participant().status(Failed, phase_ == Phase::Starting ? -1 : k_, node_.rejected(),
                                 e.what(), node_.rejected_by());
    } catch (const std::exception&) {
      // Its writer failed too: the exit says it.
    }
    throw;
  }
}

void Runner::await_finish() {
  Participant& ls = node_.participant();
  const auto t0 = Clock::now();
  const auto give_up = std::chrono::duration<double>(node_.options().give_up_s);
  try {
    // Participant::await_finish, the inputs taken from meanwhile (drain_inputs).
    while (Clock::now() - t0 <= give_up) {
      drain_inputs(nullptr);
      ls.poll_grants(kPoll);
    }
  } catch (const Finished&) {
  }
}

int Runner::run_until_finished() {
  try {
    start(kMatchTimeout);
  } catch (const Finished&) {  // the run ended before this node was ready
    return 0;
  }
  Participant& ls = node_.participant();
  const auto give_up = std::chrono::duration<double>(node_.options().give_up_s);
  auto t0 = Clock::now(), last_input = t0;
  long long wait_k = k_;
  bool reported = false;
  while (phase_ != Phase::Finished) {
    if (phase_ == Phase::Done) {
      cost::end();
      await_finish();
      phase_ = Phase::Finished;
      break;
    }
    const bool got = pump(kPoll);
    if (phase_ != Phase::Stepping) continue;
    const auto now = Clock::now();
    if (k_ != wait_k) {
      wait_k = k_;
      t0 = last_input = now;
      reported = false;
    }
    if (got) last_input = now;
    const bool granted = ls.granted() >= node_.grant_needed(k_);
    // A node with inputs reports what it waits for once its step is granted; a node with
    // none (it runs ahead of the chain up to the grant) reports the grant it waits for.
    if (!reported && now - t0 > kWaitReport && (granted || !node_.has_inputs())) {
      const std::string what = granted ? "the input" : "the grant";
      ls.status(Waiting, k_, node_.rejected(),
                "waiting for " + what + " of step " + std::to_string(k_) + node_.waiting_detail(k_),
                node_.rejected_by());
      reported = true;
    }
    if (!got && now - last_input > give_up)
      throw std::runtime_error("no input for step " + std::to_string(k_) + " in " +
                               std::to_string(node_.options().give_up_s) + " s");
  }
  return 0;
}

namespace {
// One line on stderr in one write, so that the lines of members sharing a log do not mix.
void say_failed(const std::string& component, const char* what) {
  const std::string line =
      "scole-" + component + " (pid " + std::to_string(::getpid()) + "): failed: " + what + "\n";
  std::cerr.write(line.data(), static_cast<std::streamsize>(line.size()));
  std::cerr.flush();
}
}  // namespace

int node_main(const std::string& component, int argc, char** argv, const TopicWriters& writers,
              const std::function<std::unique_ptr<Node>(NodeContext&)>& make) {
  one_malloc_arena();
  ProcessOptions o;
  try {
    o = parse_process_options(component, argc, argv);
    o.writers = writers;
    // A node that joined a run by its id reads the run's model files, unless told otherwise.
    if (!o.data_dir.empty()) ::setenv("SCOLE_DATA_DIR", o.data_dir.c_str(), 0);
    if (o.config_dir.empty())
      dds::apply_config(o.dds_profile);
    else
      dds::apply_config(o.dds_profile, o.config_dir);
  } catch (const std::exception& e) {
    std::cerr << "scole-" << component << ": error: " << e.what() << "\n";
    return 2;
  }
  try {
    NodeContext ctx(o);
    std::unique_ptr<Node> node = make(ctx);
    Runner r(*node);
    const long long first = node->first_step();
    int rc = 0;
    try {
      rc = r.run();
    } catch (const OrchestratorGone& e) {
      // Nobody is left to tell: the process ends now, within its lease. Deleting the DDS
      // entities would wait for the dead orchestrator's acknowledgements (Cyclone's writer
      // linger, for each writer with samples it did not acknowledge), and a normal exit runs
      // Fast DDS's static teardown, which sleeps 100 ms (RTPSDomain::stopAll); the other
      // members end on their own lease just as well.
      say_failed(component, e.what());
      std::fflush(nullptr);
      std::_Exit(1);
    }
    cost::write(o.name.empty() ? component : o.name, component, r.step() - first);
    for (const auto& [from, n] : node->rejected_by())
      std::cerr << "scole-" << component << ": refused " << n
                << " input samples written by participant " << from.hex()
                << " (not the member meant to write them)\n";
    return rc;
  } catch (const std::exception& e) {
    say_failed(component, e.what());
    return 1;
  }
}

}  // namespace scole::lockstep
