// scole-ring: the transport's floor for `scole bench`. One member of a bare ring of N
// processes passing one PlantState sample around: member i reads "ring/i" and writes
// "ring/(i+1) mod N", forwarding each sample from its reader's data-available listener (one
// callback a hop), with the vendor's own API and the QoS of the lockstep's endpoints (RELIABLE,
// KEEP_ALL, VOLATILE; Fast DDS with the same resource limits), and none of the lockstep runtime.
// Member 0 starts the laps and times them.
//
//   scole-ring --index I --size N --vendor cyclone|fastdds --domain D --dof DOF
//              --laps L --repeats R --out FILE [--history all|DEPTH] [--dds-profile P]
//              [--forward callback|main]
//
// --forward main (Fast DDS): the listener hands each sample's step to the main thread, which
// writes it, as the Cyclone ring must: what a thread hand-off per hop costs.
// --history DEPTH makes the endpoints KEEP_LAST DEPTH instead of KEEP_ALL (Cyclone DDS 0.10
// delivers through its shared memory only to KEEP_LAST endpoints); --dds-profile picks the XML
// configuration in config/ (default loopback; "shm" enables the vendors' shared memory).
//
// Every member writes FILE (JSON): its CPU time, context switches and samples from the first
// timed lap to the stop; member 0 also the time of each repeat of L laps. Exit 0, 1 on a
// failure (printed), 2 on a bad option.
#include <dds/dds.h>
#include <sys/resource.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "common/dds/config.hpp"
#include "idl/cyclone/scole.h"
#include "idl/fastdds/scole.h"
#include "idl/fastdds/scolePubSubTypes.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace fdds = eprosima::fastdds::dds;

constexpr long long kStop = -1000000000LL;  // the token that ends the ring
constexpr long long kWarmLaps = 200;        // untimed laps before the first repeat

struct Options {
  int index = 0, size = 4, domain = 0, dof = 150;
  std::string vendor = "cyclone", out, profile = "loopback";
  long long laps = 2000, repeats = 5;
  int depth = 0;                     // KEEP_LAST depth; 0: KEEP_ALL
  std::string forward = "callback";  // Fast DDS: write from the listener, or hand to main
};

struct Usage {
  double cpu_us = 0;
  long nvcsw = 0, nivcsw = 0;
  static Usage now() {
    rusage r{};
    ::getrusage(RUSAGE_SELF, &r);
    Usage u;
    u.cpu_us =
        1e6 * (r.ru_utime.tv_sec + r.ru_stime.tv_sec) + r.ru_utime.tv_usec + r.ru_stime.tv_usec;
    u.nvcsw = r.ru_nvcsw;
    u.nivcsw = r.ru_nivcsw;
    return u;
  }
};

// What a member does with each sample it receives; the vendor side calls on_sample() from its
// listener and forwards the step it returns (none: < kStop).
class Member {
 public:
  explicit Member(const Options& o) : o_(o) {}
  static constexpr long long kDrop = kStop - 1;

  // The step to write on, or kDrop.
  long long on_sample(long long step) {
    ++taken_;
    if (o_.index != 0) {
      if (step >= kWarmLaps && !counting_) begin();
      if (step == kStop) end();
      if (counting_ || step == kStop) ++written_;
      return step;
    }
    if (step == kStop) {
      end();
      return kDrop;
    }
    if (step < 0) {  // a warm-up token: the first one back starts the laps
      if (started_.exchange(true)) return kDrop;
      ++written_;
      return 0;
    }
    const long long lap = step + 1;  // laps completed
    if (lap == kWarmLaps) {
      begin();
      marks_.push_back(Clock::now());
    } else if (lap > kWarmLaps && (lap - kWarmLaps) % o_.laps == 0) {
      marks_.push_back(Clock::now());
    }
    ++written_;
    if (lap >= kWarmLaps + o_.laps * o_.repeats) return kStop;
    return lap;
  }
  bool started() const { return started_.load(); }
  void wait_done(std::chrono::seconds limit) {
    std::unique_lock<std::mutex> l(m_);
    if (!cv_.wait_for(l, limit, [&] { return done_; }))
      throw std::runtime_error("ring member " + std::to_string(o_.index) + ": no stop in " +
                               std::to_string(limit.count()) + " s");
  }
  nlohmann::json report() const {
    nlohmann::json j{{"index", o_.index},
                     {"size", o_.size},
                     {"vendor", o_.vendor},
                     {"cpu_us", u1_.cpu_us - u0_.cpu_us},
                     {"voluntary_switches", u1_.nvcsw - u0_.nvcsw},
                     {"involuntary_switches", u1_.nivcsw - u0_.nivcsw},
                     {"laps", o_.laps * o_.repeats},
                     {"written", written_ - written0_},
                     {"taken", taken_ - taken0_}};
    if (o_.index == 0) {
      std::vector<double> us;
      for (size_t i = 1; i < marks_.size(); ++i)
        us.push_back(std::chrono::duration<double, std::micro>(marks_[i] - marks_[i - 1]).count() /
                     static_cast<double>(o_.laps));
      j["us_per_lap"] = us;
    }
    return j;
  }

 private:
  void begin() {
    counting_ = true;
    u0_ = Usage::now();
    written0_ = written_;
    taken0_ = taken_;
  }
  void end() {
    u1_ = Usage::now();
    std::lock_guard<std::mutex> l(m_);
    done_ = true;
    cv_.notify_all();
  }
  Options o_;
  std::atomic<bool> started_{false};
  bool counting_ = false, done_ = false;
  long long written_ = 0, taken_ = 0, written0_ = 0, taken0_ = 0;
  Usage u0_, u1_;
  std::vector<Clock::time_point> marks_;
  std::mutex m_;
  std::condition_variable cv_;
};

template <class F>
bool wait_until(F reached, std::chrono::seconds limit) {
  const auto t0 = Clock::now();
  while (!reached()) {
    if (Clock::now() - t0 > limit) return false;
    ::usleep(1000);  // polling the match count during discovery only
  }
  return true;
}

std::string topic_of(int i) { return "ring/" + std::to_string(i); }

// The steps a listener hands to the main thread, which writes them (until the stop token).
class Handoff {
 public:
  void push(long long step) {
    const std::lock_guard<std::mutex> l(m_);
    q_.push_back(step);
    cv_.notify_one();
  }
  template <class Write>
  void forward(Write write) {
    for (;;) {
      std::vector<long long> steps;
      {
        std::unique_lock<std::mutex> l(m_);
        cv_.wait(l, [&] { return !q_.empty(); });
        steps.swap(q_);
      }
      for (long long k : steps) {
        write(k);
        if (k == kStop) return;
      }
    }
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<long long> q_;
};

// ---- Cyclone DDS ----
struct CycloneRing {
  Member& member;
  dds_entity_t participant = 0, reader = 0, writer = 0;

  // The listener takes the sample and hands its step to the main thread, which writes it:
  // with Cyclone DDS 0.10, a dds_write from within the data-available listener (on the
  // receive thread) stalled the ring after a few laps (loaned or copied sample alike).
  static void on_data(dds_entity_t rd, void* arg) {
    auto* self = static_cast<CycloneRing*>(arg);
    for (;;) {
      void* p = &self->in;
      dds_sample_info_t info{};
      const dds_return_t n = dds_take(rd, &p, &info, 1, 1);
      if (n <= 0) return;
      if (!info.valid_data) continue;
      const long long next = self->member.on_sample(self->in.step);
      if (next == Member::kDrop) continue;
      self->in.step = next;
      self->handoff.push(next);
    }
  }
  Handoff handoff;
  void forward_loop(scole_PlantState& s) {
    handoff.forward([&](long long k) {
      s.step = k;
      dds_write(writer, &s);
    });
  }
  scole_PlantState in{};

  CycloneRing(const Options& o, Member& m) : member(m) {
    participant = dds_create_participant(static_cast<dds_domainid_t>(o.domain), nullptr, nullptr);
    if (participant < 0) throw std::runtime_error("dds_create_participant failed");
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(5));
    if (o.depth > 0)
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, o.depth);
    else
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    const dds_entity_t tin = dds_create_topic(participant, &scole_PlantState_desc,
                                              topic_of(o.index).c_str(), nullptr, nullptr);
    const dds_entity_t tout =
        dds_create_topic(participant, &scole_PlantState_desc,
                         topic_of((o.index + 1) % o.size).c_str(), nullptr, nullptr);
    writer = dds_create_writer(participant, tout, q, nullptr);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &CycloneRing::on_data);
    reader = dds_create_reader(participant, tin, q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    if (tin < 0 || tout < 0 || writer < 0 || reader < 0)
      throw std::runtime_error("Cyclone: cannot create the ring's endpoints");
  }
  ~CycloneRing() {
    dds_delete(participant);
    dds_sample_free(&in, &scole_PlantState_desc, DDS_FREE_CONTENTS);
  }
  bool matched() {
    dds_publication_matched_status_t p{};
    dds_subscription_matched_status_t s{};
    dds_get_publication_matched_status(writer, &p);
    dds_get_subscription_matched_status(reader, &s);
    return p.current_count >= 1 && s.current_count >= 1;
  }
  void write(scole_PlantState& s, long long step) {
    s.step = step;
    dds_write(writer, &s);
  }
  void flush() { dds_wait_for_acks(writer, DDS_SECS(1)); }
};

// ---- Fast DDS ----
struct FastRing : fdds::DataReaderListener {
  Member& member;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* pub = nullptr;
  fdds::Subscriber* sub = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;
  scole::PlantState sample;

  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const long long next = member.on_sample(sample.step());
      if (next == Member::kDrop) continue;
      if (handoff_on) {
        handoff.push(next);
        continue;
      }
      sample.step(next);
      writer->write(&sample);
    }
  }
  bool handoff_on = false;  // --forward main
  Handoff handoff;
  void forward_loop(scole::PlantState& s) {
    handoff.forward([&](long long k) {
      s.step(k);
      writer->write(&s);
    });
  }

  static void limits(fdds::ResourceLimitsQosPolicy& r) {
    r.max_instances = 256;
    r.max_samples_per_instance = 400;
    r.max_samples = r.max_instances * r.max_samples_per_instance;
  }

  FastRing(const Options& o, Member& m) : member(m), handoff_on(o.forward == "main") {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    participant = f->create_participant(static_cast<fdds::DomainId_t>(o.domain),
                                        fdds::PARTICIPANT_QOS_DEFAULT);
    if (participant == nullptr) throw std::runtime_error("Fast DDS create_participant failed");
    fdds::TypeSupport type(new scole::PlantStatePubSubType());
    type.register_type(participant);
    fdds::Topic* tin =
        participant->create_topic(topic_of(o.index), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* tout = participant->create_topic(topic_of((o.index + 1) % o.size),
                                                  type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataWriterQos wq = pub->get_default_datawriter_qos();
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5, 0);
    wq.history().kind = o.depth > 0 ? fdds::KEEP_LAST_HISTORY_QOS : fdds::KEEP_ALL_HISTORY_QOS;
    wq.history().depth = o.depth > 0 ? o.depth : 1;
    wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    limits(wq.resource_limits());
    fdds::DataReaderQos rq = sub->get_default_datareader_qos();
    rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rq.history().kind = o.depth > 0 ? fdds::KEEP_LAST_HISTORY_QOS : fdds::KEEP_ALL_HISTORY_QOS;
    rq.history().depth = o.depth > 0 ? o.depth : 1;
    rq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    limits(rq.resource_limits());
    writer = pub->create_datawriter(tout, wq);
    reader = sub->create_datareader(tin, rq, this, fdds::StatusMask::data_available());
    if (tin == nullptr || tout == nullptr || writer == nullptr || reader == nullptr)
      throw std::runtime_error("Fast DDS: cannot create the ring's endpoints");
  }
  ~FastRing() {
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  bool matched() {
    fdds::PublicationMatchedStatus p;
    fdds::SubscriptionMatchedStatus s;
    writer->get_publication_matched_status(p);
    reader->get_subscription_matched_status(s);
    return p.current_count >= 1 && s.current_count >= 1;
  }
  void write(scole::PlantState& s, long long step) {
    s.step(step);
    writer->write(&s);
  }
  void flush() { writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0)); }
};

template <class Ring, class Sample>
void run(const Options& o, Member& m, Ring& ring, Sample& s) {
  if (!wait_until([&] { return ring.matched(); }, std::chrono::seconds(30)))
    throw std::runtime_error("ring member " + std::to_string(o.index) + ": not matched in 30 s");
  if (o.index == 0) {
    // Warm-up tokens until one comes back (one written before the whole ring matched is lost).
    const auto t0 = Clock::now();
    for (long long attempt = 1; !m.started(); ++attempt) {
      if (Clock::now() - t0 > std::chrono::seconds(30))
        throw std::runtime_error("ring: no token came back in 30 s");
      ring.write(s, -attempt);
      for (int i = 0; i < 100 && !m.started(); ++i) ::usleep(1000);  // re-send after 100 ms
    }
  }
  if constexpr (std::is_same_v<Ring, CycloneRing>) {
    ring.forward_loop(s);
  } else {
    if (ring.handoff_on) ring.forward_loop(s);
  }
  m.wait_done(std::chrono::seconds(600));
  ring.flush();
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) throw std::invalid_argument(a + ": a value is expected");
    const std::string v = argv[++i];
    if (a == "--index")
      o.index = std::stoi(v);
    else if (a == "--size")
      o.size = std::stoi(v);
    else if (a == "--vendor")
      o.vendor = v;
    else if (a == "--domain")
      o.domain = std::stoi(v);
    else if (a == "--dof")
      o.dof = std::stoi(v);
    else if (a == "--laps")
      o.laps = std::stoll(v);
    else if (a == "--repeats")
      o.repeats = std::stoll(v);
    else if (a == "--out")
      o.out = v;
    else if (a == "--dds-profile")
      o.profile = v;
    else if (a == "--forward") {
      if (v != "callback" && v != "main")
        throw std::invalid_argument("--forward " + v + ": expected callback or main");
      o.forward = v;
    } else if (a == "--history") {
      if (v == "all")
        o.depth = 0;
      else if ((o.depth = std::atoi(v.c_str())) < 1 || std::to_string(o.depth) != v)
        throw std::invalid_argument("--history " + v + ": expected all or a depth >= 1");
    } else
      throw std::invalid_argument("unknown option " + a);
  }
  if (o.size < 2 || o.index < 0 || o.index >= o.size || o.laps < 1 || o.repeats < 1 || o.dof < 1 ||
      (o.vendor != "cyclone" && o.vendor != "fastdds") || o.out.empty())
    throw std::invalid_argument(
        "expected 0 <= --index < --size, --size >= 2, --laps, --repeats, "
        "--dof >= 1, --vendor cyclone|fastdds, --history all|DEPTH >= 1 and --out FILE");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse(argc, argv);
    scole::dds::apply_config(o.profile);
  } catch (const std::exception& e) {
    std::cerr << "scole-ring: error: " << e.what() << "\n";
    return 2;
  }
  try {
    Member m(o);
    const auto n = static_cast<size_t>(o.dof);
    std::vector<double> big(n, 1.0), small(15, 1.0);
    if (o.vendor == "cyclone") {
      CycloneRing d(o, m);
      scole_PlantState s{};
      s.run_id = const_cast<char*>("bench");
      auto lend = [](dds_sequence_double& q, std::vector<double>& v) {
        q._maximum = q._length = static_cast<uint32_t>(v.size());
        q._buffer = v.data();
        q._release = false;
      };
      lend(s.x, big);
      lend(s.x_dot, big);
      lend(s.x_ddot, big);
      lend(s.u, small);
      lend(s.u_dot, small);
      lend(s.energy_mode, small);
      run(o, m, d, s);
    } else {
      FastRing d(o, m);
      scole::PlantState s;
      s.run_id("bench");
      s.x(big);
      s.x_dot(big);
      s.x_ddot(big);
      s.u(small);
      s.u_dot(small);
      s.energy_mode(small);
      run(o, m, d, s);
    }
    std::ofstream(o.out) << m.report().dump() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "scole-ring " << o.index << " (pid " << ::getpid() << "): failed: " << e.what()
              << "\n";
    return 1;
  }
}
