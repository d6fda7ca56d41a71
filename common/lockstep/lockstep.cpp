#include "common/lockstep/lockstep.hpp"

#include <fcntl.h>
#include <malloc.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "common/lockstep/record_batch.hpp"
#include "common/paths/paths.hpp"
#include "common/proof/proof.hpp"

namespace scole::lockstep {

namespace {
long long parse_int(const std::string& key, const std::string& v) {
  try {
    size_t used = 0;
    const long long x = std::stoll(v, &used);
    if (used == v.size()) return x;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument(key + " " + v + ": expected an integer");
}

// "--key X", or "'key' = X" for a registry entry's key.
std::string named(const std::string& key, long long x) {
  return key + (key[0] == '\'' ? " = " : " ") + std::to_string(x);
}

// --steps: -1 (the scenario's) or 1..kMaxSteps.
long long checked_steps(const std::string& key, long long x) {
  if (x == -1 || (x >= 1 && x <= kMaxSteps)) return x;
  throw std::invalid_argument(named(key, x) + ": expected -1 (the scenario's) or 1.." +
                              std::to_string(kMaxSteps));
}

// The integer entry `key` of a registry file; `fallback` when it is absent. A fraction, a
// string or a number beyond a long long is refused naming the key (nlohmann's value() would
// convert 1.5 to 1 and 1e20 to whatever the cast gives).
long long registry_int(const nlohmann::json& j, const std::string& key, long long fallback) {
  const auto it = j.find(key);
  if (it == j.end()) return fallback;
  if (it->is_number_unsigned() &&
      it->get<unsigned long long>() > static_cast<unsigned long long>(LLONG_MAX))
    throw std::invalid_argument("'" + key + "' = " + it->dump() + ": expected an integer");
  if (!it->is_number_integer())
    throw std::invalid_argument("'" + key + "' = " + it->dump() + ": expected an integer");
  return it->get<long long>();
}
}  // namespace

long long checked_in_range(const std::string& what, long long x, long long lo, long long hi) {
  if (x < lo || x > hi)
    throw std::invalid_argument(named(what, x) + ": expected " + std::to_string(lo) + ".." +
                                std::to_string(hi));
  return x;
}

namespace {
// --join RUN_ID: what the run's registry entry says (run id, domain, vendor, profile, scenario,
// steps); options given on the command line win.
void join_from_registry(const std::string& id, ProcessOptions& o, bool& have_domain,
                        std::string& secure_root) {
  // Only an entry of the user's private registry, a file of the user's that no one else may
  // write (common/paths/paths.hpp): what it names (a scenario, a DDS configuration, a DDS
  // Security folder) is loaded as is.
  std::string path, text;
  try {
    path = private_run_dir(false) + "/" + checked_run_id(id, "run id") + ".json";
    const auto read = read_private_file(path);
    if (!read) throw std::invalid_argument("no run " + id + " registered (" + path + ")");
    text = *read;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--join " + id + ": " + e.what());
  }
  nlohmann::json j;
  long long pid = 0;
  try {
    j = nlohmann::json::parse(text);
    o.run_id = j.at("run_id").get<std::string>();
    if (!j.contains("domain")) throw std::invalid_argument("'domain' is missing");
    o.domain = static_cast<std::uint32_t>(
        checked_in_range("'domain'", registry_int(j, "domain", 0), 0, kMaxDomain));
    o.vendor = dds::vendor_from_string(j.at("dds").get<std::string>());
    o.dds_profile = j.value("dds_profile", o.dds_profile);
    o.scenario_path = j.at("scenario").get<std::string>();
    o.steps = checked_steps("'steps'", registry_int(j, "steps", o.steps));
    o.config_dir = j.value("config_dir", std::string());
    o.data_dir = j.value("data_dir", std::string());
    o.grant_window = checked_in_range(
        "'grant_window'", registry_int(j, "grant_window", o.grant_window), 1, kMaxGrantWindow);
    o.record_batch =
        checked_record_batch(registry_int(j, "record_batch", o.record_batch), "'record_batch'");
    o.lease = std::chrono::milliseconds(
        checked_in_range("'lease_ms'", registry_int(j, "lease_ms", o.lease.count()),
                         kLeaseMin.count(), kLeaseMax.count()));
    secure_root = j.value("secure_dir", std::string());
    const auto key = j.find("run_key");
    if (key == j.end() || !key->is_string() || !proof::is_key(key->get<std::string>()))
      throw std::invalid_argument("'run_key': expected 64 hex digits");
    o.key = key->get<std::string>();
    o.orchestrator = dds::Source::from_hex(j.value("orchestrator_id", std::string()));
    pid = checked_in_range("'pid'", registry_int(j, "pid", 0), 0, INT_MAX);
  } catch (const std::exception& e) {
    throw std::invalid_argument("--join " + id + ": " + path + ": " + e.what());
  }
  if (pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH)
    throw std::invalid_argument("--join " + id + ": the run is over: its orchestrator (pid " +
                                std::to_string(pid) + ") is gone (" + path +
                                " is stale; the next scole run or scole swap removes it)");
  have_domain = true;
}
}  // namespace

ProcessOptions parse_process_options(const std::string& component, int argc, char** argv) {
  ProcessOptions o;
  o.component = component;
  bool have_domain = false;
  std::string secure_root;  // a secured run's secure/ folder, from its registry entry
  // --join first: the explicit options below override what the registry says.
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--join")
      join_from_registry(argv[i + 1], o, have_domain, secure_root);
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    if (i + 1 >= argc) throw std::invalid_argument(key + ": missing value");
    const std::string v = argv[++i];
    if (key == "--scenario")
      o.scenario_path = v;
    else if (key == "--run-id")
      o.run_id = v;
    else if (key == "--domain") {
      o.domain =
          static_cast<std::uint32_t>(checked_in_range(key, parse_int(key, v), 0, kMaxDomain));
      have_domain = true;
    } else if (key == "--dds")
      o.vendor = dds::vendor_from_string(v);
    else if (key == "--steps")
      o.steps = checked_steps(key, parse_int(key, v));
    else if (key == "--give-up-s")
      o.give_up_s = static_cast<double>(parse_int(key, v));
    else if (key == "--dds-profile")
      o.dds_profile = v;
    else if (key == "--instance")
      o.name = v;
    else if (key == "--secure")
      o.secure_dir = v;
    else if (key == "--grant-window")
      o.grant_window = checked_in_range(key, parse_int(key, v), 1, kMaxGrantWindow);
    else if (key == "--record-batch")
      o.record_batch = checked_record_batch(parse_int(key, v), key);
    else if (key == "--lease-ms")
      o.lease = std::chrono::milliseconds(
          checked_in_range(key, parse_int(key, v), kLeaseMin.count(), kLeaseMax.count()));
    else if (key == "--token")
      o.token = v;
    else if (key == "--key-file") {
      o.key = read_key_file(v, key);
      o.key_file = v;
    } else if (key == "--orchestrator") {
      o.orchestrator = dds::Source::from_hex(v);
      if (!o.orchestrator.known())
        throw std::invalid_argument("--orchestrator " + v + ": expected 24 hex digits");
    } else if (key == "--join")
      continue;
    else
      throw std::invalid_argument("unknown option " + key);
  }
  if (o.scenario_path.empty()) throw std::invalid_argument("--scenario is required");
  if (o.run_id.empty()) throw std::invalid_argument("--run-id is required");
  if (!have_domain) throw std::invalid_argument("--domain is required");
  if (o.vendor == dds::Vendor::InProcess)
    throw std::invalid_argument(
        "--dds inprocess: a process on the in-process bus reaches no other process; expected "
        "cyclone or fastdds");
  if (o.name.empty()) o.name = component;
  if (o.secure_dir.empty() && !secure_root.empty()) o.secure_dir = secure_root + "/" + o.name;
  if (!o.secure_dir.empty()) dds::Security::in_dir(o.secure_dir).check("--secure " + o.secure_dir);
  if (o.key.empty())
    throw std::invalid_argument(
        "no run key: give --key-file FILE (the run's <run_id>.key in its orchestrator's "
        "private registry), --key-file - (the key on stdin, as the orchestrator gives it to "
        "the members it starts) or --join RUN_ID");
  return o;
}

std::vector<std::string> process_arguments(const ProcessOptions& o) {
  std::vector<std::string> a = {
      "--scenario",     o.scenario_path,
      "--run-id",       o.run_id,
      "--domain",       std::to_string(o.domain),
      "--dds",          std::string(dds::to_string(o.vendor)),
      "--steps",        std::to_string(o.steps),
      "--give-up-s",    std::to_string(static_cast<long long>(o.give_up_s)),
      "--dds-profile",  o.dds_profile,
      "--instance",     o.name.empty() ? o.component : o.name,
      "--grant-window", std::to_string(o.grant_window),
      "--record-batch", std::to_string(o.record_batch),
      "--lease-ms",     std::to_string(o.lease.count()),
      "--token",        o.token};
  if (!o.key_file.empty()) a.insert(a.end(), {"--key-file", o.key_file});
  if (o.orchestrator.known()) a.insert(a.end(), {"--orchestrator", o.orchestrator.hex()});
  if (!o.secure_dir.empty()) a.insert(a.end(), {"--secure", o.secure_dir});
  return a;
}

void one_malloc_arena() {
  if (std::getenv("MALLOC_ARENA_MAX") == nullptr) ::mallopt(M_ARENA_MAX, 1);
}

namespace {
// The run key on stdin (--key-file -): a pipe the orchestrator wrote it to, or what a
// [[launch]] command passed on (ssh passes stdin to the remote command).
std::string read_key_stdin(const std::string& where) {
  std::string key;
  char buf[128];
  for (;;) {
    const ssize_t n = ::read(0, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::invalid_argument(where + std::strerror(errno));
    if (n == 0 || key.size() > 128) break;
    key.append(buf, static_cast<std::size_t>(n));
    if (key.find('\n') != std::string::npos) break;
  }
  key = key.substr(0, key.find('\n'));
  if (!key.empty() && key.back() == '\r') key.pop_back();
  if (!proof::is_key(key)) throw std::invalid_argument(where + "expected 64 hex digits");
  return key;
}
}  // namespace

std::string read_key_file(const std::string& path, const std::string& what) {
  const std::string where = what + " " + path + ": ";
  if (path == "-") return read_key_stdin(where + "stdin: ");
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw std::invalid_argument(where + std::strerror(errno));
  struct stat st {};
  char buf[128];
  ssize_t n = -1;
  std::string wrong;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
    wrong = "not a regular file";
  else if (st.st_uid != ::geteuid())
    wrong = "owned by uid " + std::to_string(st.st_uid) + ", not by this user";
  else if ((st.st_mode & 077) != 0)
    wrong = "other users may read or write it (a run key is 0600)";
  else
    n = ::read(fd, buf, sizeof buf);
  ::close(fd);
  if (!wrong.empty()) throw std::invalid_argument(where + wrong);
  std::string key(buf, static_cast<std::size_t>(std::max<ssize_t>(n, 0)));
  while (!key.empty() && (key.back() == '\n' || key.back() == '\r')) key.pop_back();
  if (!proof::is_key(key)) throw std::invalid_argument(where + "expected 64 hex digits");
  return key;
}

std::string grant_proof(const std::string& key, const dds::StepGrantSample& g) {
  proof::Fields f;
  f.add("grant").add(g.run_id).add(g.step_max).add(g.dt_ns).add(g.finish ? 1 : 0);
  f.add(g.swap_step).add(g.swap_from).add(g.swap_to).add(g.member_name).add(g.member_id);
  f.add(g.seq);
  return proof::make(key, f);
}

std::string status_proof(const std::string& key, const dds::StatusSample& s,
                         const std::string& token, const dds::Source& writer) {
  proof::Fields f;
  f.add("status").add(s.run_id).add(s.component).add(s.step).add(s.state).add(s.text);
  f.add(s.pid).add(s.ready ? 1 : 0).add(s.rejected).add(s.refused_from).add(s.refused_count);
  f.add(s.seq).add(token).add(writer.hex());
  return proof::make(key, f);
}

namespace {
// A Fast DDS participant's lease is the writers' (dds::make_participant): a Fast DDS reader
// elsewhere sees the process stopped or gone only by it. A Cyclone member's participant keeps
// Cyclone's default (10 s): every reader of its writers sees their own lease (only the
// orchestrator's participant must have a short one, for the Fast DDS members of a mixed run).
std::chrono::nanoseconds participant_lease(const ProcessOptions& o) {
  return o.vendor == dds::Vendor::FastDds ? std::chrono::nanoseconds(o.lease)
                                          : std::chrono::nanoseconds(0);
}
}  // namespace

Participant::Participant(const ProcessOptions& o)
    : Participant(o,
                  dds::make_participant(
                      o.vendor, o.domain,
                      o.secure_dir.empty() ? dds::Security{} : dds::Security::in_dir(o.secure_dir),
                      participant_lease(o))) {}

Participant::Participant(const ProcessOptions& o, std::unique_ptr<dds::Participant> p)
    : o_(o),
      dds_(std::move(p)),
      grants_(dds_->make_reader<dds::StepGrantSample>(kTopicGrant, {true, 0, o.lease})),
      status_(dds_->make_writer<dds::StatusSample>(kTopicStatus, {true, 0, o.lease})) {
  orchestrator_ = o.orchestrator;
}

namespace {
std::size_t matches(dds::Reader<dds::StepGrantSample>& r) { return r.matched_writers(); }
std::size_t matches(dds::Writer<dds::StatusSample>& w) { return w.matched_readers(); }
bool wait_matches(dds::Reader<dds::StepGrantSample>& r, std::size_t n, std::chrono::nanoseconds t) {
  return r.wait_for_writers(n, t);
}
bool wait_matches(dds::Writer<dds::StatusSample>& w, std::size_t n, std::chrono::nanoseconds t) {
  return w.wait_for_readers(n, t);
}

// Waits until `e` (the grant reader, the status writer) matched an endpoint of participant
// `who` (any endpoint, when `who` is not known or the transport cannot list its matches), and
// for the vendor's own signal of a match (Writer::wait_for_readers); false at `deadline`. An
// outsider's endpoint does not stand in for the orchestrator's.
template <class Endpoint>
bool wait_for_source(Endpoint& e, const dds::Source& who,
                     std::chrono::steady_clock::time_point deadline) {
  for (;;) {
    const auto left = std::max<std::chrono::nanoseconds>(
        deadline - std::chrono::steady_clock::now(), std::chrono::nanoseconds(0));
    const auto sources = who.known() ? e.matched_sources() : std::nullopt;
    if (!sources || std::find(sources->begin(), sources->end(), who) != sources->end())
      return wait_matches(e, 1, left);
    if (left <= std::chrono::nanoseconds(0)) return false;
    wait_matches(e, matches(e) + 1,
                 std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(10)));
  }
}
}  // namespace

bool Participant::wait_matched(std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const bool ok = wait_for_source(*grants_, orchestrator_, deadline) &&
                  wait_for_source(*status_, orchestrator_, deadline);
  orchestrator_matched_ = orchestrator_matched_ || ok;
  return ok;
}

void Participant::check_orchestrator() {
  // In process, the orchestrator is the caller: nothing to watch.
  if (dds_->vendor() == dds::Vendor::InProcess) return;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_check_) return;
  next_check_ = now + std::chrono::milliseconds(20);
  // Whether the orchestrator's participant (known from the command line, or from the first
  // grant that proved the key) is among the grant writers' now, and was once.
  bool unlisted = false;
  if (orchestrator_.known())
    if (const auto sources = grants_->matched_sources()) {
      const bool listed =
          std::find(sources->begin(), sources->end(), orchestrator_) != sources->end();
      unlisted = orchestrator_listed_ && !listed;
      orchestrator_listed_ = orchestrator_listed_ || listed;
    }
  // No grant writer alive any more, the orchestrator's among them: its lease expired. Before
  // the orchestrator's writer was seen, no writer's lease (an outsider's) says anything of it;
  // an outsider's live writer beside it leaves the orchestrator's end to its participant's
  // lease (below: its writers unmatch).
  const dds::WriterLiveliness l = grants_->liveliness();
  const bool seen = orchestrator_.known() ? orchestrator_listed_ : orchestrator_matched_;
  if (seen && l.not_alive > 0 && l.alive == 0)
    throw OrchestratorGone("the orchestrator is gone: its grant writer's liveliness lease (" +
                           std::to_string(o_.lease.count()) + " ms) expired");
  // Cyclone ends a participant whose automatic lease expired: its writers unmatch.
  if (unlisted || (seen && grants_->matched_writers() == 0))
    throw OrchestratorGone("the orchestrator is gone: its grant writer unmatched (lease " +
                           std::to_string(o_.lease.count()) + " ms)");
}

void Participant::status(State state, long long step, long long rejected, const std::string& text,
                         const std::map<dds::Source, long long>& refused) {
  dds::StatusSample s;
  s.run_id = o_.run_id;
  s.component = o_.name.empty() ? o_.component : o_.name;
  s.step = step;
  s.state = state;
  s.text = text;
  s.pid = static_cast<std::int32_t>(::getpid());
  s.ready = state != Starting;
  s.rejected = rejected;
  // The inputs' refusals and the grants', at most kRefusalSources participants named.
  std::map<dds::Source, long long> all;
  for (const auto& [from, n] : refused) count_refusal(all, from, n);
  for (const auto& [from, n] : grants_refused_) count_refusal(all, from, n);
  for (const auto& [from, n] : all) {
    s.refused_from.push_back(from.known() ? from.hex() : "others");
    s.refused_count.push_back(n);
  }
  s.seq = ++status_seq_;
  s.proof = status_proof(o_.key, s, o_.token, dds_->id());
  status_->write(s);
}

bool Participant::status_delivered(std::chrono::nanoseconds timeout) {
  return status_->wait_for_acknowledgments(timeout);
}

void Participant::poll_grants(std::chrono::nanoseconds timeout) {
  grant_buf_.clear();
  grant_from_.clear();
  grants_->take_from(grant_buf_, &grant_from_, timeout);
  for (std::size_t i = 0; i < grant_buf_.size(); ++i) {
    auto& g = grant_buf_[i];
    if (take_grant(g, grant_from_[i])) {
      if (g.finish) finished_ = true;
      if (g.step_max > granted_) granted_ = g.step_max;
      if (g.swap_step.size() != last_grant_.swap_step.size()) ++swaps_version_;
      if (g.member_name != last_grant_.member_name || g.member_id != last_grant_.member_id) {
        roster_.clear();
        members_.clear();
        for (std::size_t i = 0; i < g.member_name.size() && i < g.member_id.size(); ++i) {
          const dds::Source id = dds::Source::from_hex(g.member_id[i]);
          roster_[g.member_name[i]] = id;
          members_[id] = g.member_name[i];
        }
        ++roster_version_;
      }
      last_grant_ = g;
    }
    grants_->give_back(std::move(g));
  }
  if (finished_) throw Finished{};
  check_orchestrator();
}

// A grant of this run, written by the orchestrator's participant (when it is known: from the
// command line, the registry, or the first grant that proved the key), later than the last one
// taken and proven with the run key. Any other is refused, counted against its writer.
bool Participant::take_grant(const dds::StepGrantSample& g, const dds::Source& from) {
  const bool ours = g.run_id == o_.run_id && (!orchestrator_.known() || from == orchestrator_) &&
                    g.seq > grant_seq_ && proof::same(grant_proof(o_.key, g), g.proof);
  if (!ours) {
    count_refusal(grants_refused_, from);
    return false;
  }
  orchestrator_ = from;
  grant_seq_ = g.seq;
  return true;
}

Vetted Participant::vet(const std::string& member, const dds::Source& from) const {
  if (roster_.empty()) return Vetted::Member;
  auto it = members_.find(from);
  if (it == members_.end()) return Vetted::Unknown;
  return member.empty() || it->second == member ? Vetted::Member : Vetted::Other;
}

std::optional<std::size_t> Participant::count_members(
    const std::optional<std::vector<dds::Source>>& sources, const std::string& member,
    bool orchestrator) const {
  if (!sources) return std::nullopt;
  std::size_t n = 0;
  for (const dds::Source& s : *sources) {
    if (orchestrator && orchestrator_.known() && s == orchestrator_) {
      ++n;
      continue;
    }
    auto it = members_.find(s);
    if (it != members_.end() && (member.empty() || it->second == member)) ++n;
  }
  return n;
}

std::string TopicWriters::of(const std::string& topic) const {
  for (const auto& [t, member] : rules) {
    const bool prefix = !t.empty() && t.back() == '*';
    if (prefix ? topic.compare(0, t.size() - 1, t, 0, t.size() - 1) == 0 : topic == t)
      return member;
  }
  return "";
}

void Participant::await_finish() {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    for (;;) {
      poll_grants(std::chrono::milliseconds(20));
      if (std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(o_.give_up_s))
        return;
    }
  } catch (const Finished&) {
  }
}

}  // namespace scole::lockstep
