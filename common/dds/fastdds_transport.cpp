// Fast DDS implementation of the transport facade.
#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/dds/fastdds_entities.hpp"
#include "common/dds/vendor_factories.hpp"
#include "idl/fastdds/scole.h"
#include "idl/fastdds/scolePubSubTypes.h"
#include "idl/fastdds_traits.hpp"

namespace scole::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

constexpr std::chrono::seconds kMaxBlocking{5};

// Waits on one entity's status condition, enabled for `mask` only. Must be destroyed before
// the entity (declare it after the entity's owner).
class StatusWaiter {
 public:
  StatusWaiter(fdds::StatusCondition& condition, const fdds::StatusMask& mask)
      : condition_(condition) {
    if (condition_.set_enabled_statuses(mask) != ReturnCode_t::RETCODE_OK ||
        waitset_.attach_condition(condition_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS: cannot attach a status condition to a WaitSet");
    }
  }
  ~StatusWaiter() { waitset_.detach_condition(condition_); }
  StatusWaiter(const StatusWaiter&) = delete;
  StatusWaiter& operator=(const StatusWaiter&) = delete;

  // Waits until `reached()` holds or `timeout` passes; `reached` reads the status, which
  // resets the condition's trigger, so each wait sleeps until the next status change.
  template <class Predicate>
  bool wait_until(Predicate reached, std::chrono::nanoseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      if (reached()) {
        return true;
      }
      const auto left = deadline - Clock::now();
      if (left <= Clock::duration::zero()) {
        return false;
      }
      fdds::ConditionSeq active;
      waitset_.wait(active, fastdds::to_duration(left));  // timeout is checked above
    }
  }

 private:
  fdds::StatusCondition& condition_;
  fdds::WaitSet waitset_;
};

// The participants of the endpoints one writer or reader matched, kept from its matched
// listener (Fast DDS 2.9 does not list matched endpoints: get_matched_* are unsupported). One
// call per match or unmatch, in order: the count it states tells which it was.
class MatchedSet {
 public:
  void changed(const fdds::InstanceHandle_t& h, std::int32_t current_count) {
    std::array<std::uint8_t, 16> key{};
    for (std::size_t i = 0; i < key.size(); ++i) key[i] = h.value[i];
    std::lock_guard<std::mutex> lock(mutex_);
    if (current_count > static_cast<std::int32_t>(matched_.size())) {
      Source s;  // the GUID's prefix is the participant's
      std::memcpy(s.prefix.data(), key.data(), s.prefix.size());
      matched_[key] = s;
      ever_.insert(s);
    } else if (current_count < static_cast<std::int32_t>(matched_.size())) {
      matched_.erase(key);
    }
  }
  std::vector<Source> sources() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Source> out;
    for (const auto& m : matched_) out.push_back(m.second);
    return out;
  }
  // Whether an endpoint of participant `p` was ever matched, and whether one is now.
  bool ever(const Source& p) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return ever_.count(p) > 0;
  }
  bool now(const Source& p) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& m : matched_)
      if (m.second == p) return true;
    return false;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::array<std::uint8_t, 16>, Source> matched_;
  std::set<Source> ever_;
};

// The remote participants Fast DDS dropped because their DDSI participant lease expired
// (nothing heard from them for as long as they announced: stopped, dead, cut off), in the
// order dropped; a participant deleted in good order is removed, not dropped, and not here.
// Fast DDS 2.9 needs it for liveliness: a reader's AUTOMATIC writers are asserted alive by a
// liveliness message of any remote participant (LivelinessManager::assert_liveliness asserts
// every writer of the kind; eProsima/Fast-DDS#4373, fixed by PR #4501 in later releases), so
// one participant's writers never lose their lease while another participant's are alive. The
// participant lease is tracked per participant (PDP::check_remote_participant_liveliness: the
// last message received from it plus its lease).
class DroppedParticipants {
 public:
  void add(const Source& p) {
    std::lock_guard<std::mutex> lock(mutex_);
    dropped_.push_back(p);
  }
  // The participants dropped from the `from`-th on; `from` becomes the count so far.
  std::vector<Source> since(std::size_t& from) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Source> out;
    if (from < dropped_.size())
      out.assign(dropped_.begin() + static_cast<std::ptrdiff_t>(from), dropped_.end());
    from = dropped_.size();
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Source> dropped_;
};

struct ParticipantEvents final : fdds::DomainParticipantListener {
  explicit ParticipantEvents(std::shared_ptr<DroppedParticipants> d) : dropped(std::move(d)) {}
  using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
  void on_participant_discovery(fdds::DomainParticipant*, Info&& info) override {
    if (info.status != Info::DROPPED_PARTICIPANT) return;
    Source p;
    std::memcpy(p.prefix.data(), info.info.m_guid.guidPrefix.value, p.prefix.size());
    dropped->add(p);
  }
  std::shared_ptr<DroppedParticipants> dropped;
};

struct WriterMatches final : fdds::DataWriterListener {
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    set.changed(s.last_subscription_handle, s.current_count);
  }
  MatchedSet set;
};
struct ReaderMatches final : fdds::DataReaderListener {
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    set.changed(s.last_publication_handle, s.current_count);
  }
  MatchedSet set;
};

// Durable: TRANSIENT_LOCAL; the writer keeps the last sample per instance (KEEP_LAST 1), a
// reader everything it receives (KEEP_ALL: a burst on one instance never overwrites a sample
// not yet taken).
void make_durable(fdds::DurabilityQosPolicy& d, fdds::HistoryQosPolicy& h, const EndpointQos& o,
                  bool writer) {
  if (writer && o.depth > 0 && !o.transient_local) {
    h.kind = fdds::KEEP_LAST_HISTORY_QOS;
    h.depth = o.depth;
  }
  if (o.transient_local) {
    d.kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    if (writer) {
      h.kind = fdds::KEEP_LAST_HISTORY_QOS;
      h.depth = 1;
    }
  }
}

template <class T>
class FastDdsWriter final : public Writer<T> {
 public:
  using Tr = fastdds::Traits<T>;
  FastDdsWriter(std::shared_ptr<fastdds::Publisher> publisher,
                std::shared_ptr<fastdds::Topic> topic, const EndpointQos& o)
      : writer_(publisher, std::move(topic), qos(*publisher, o), &matches_),
        matched_(writer_.get()->get_statuscondition(), fdds::StatusMask::publication_matched()) {}

  void write(const T& sample) override {
    const detail::IoSpan span(detail::IoSpan::Write);
    Tr::to_wire(sample, wire_);
    if (!writer_.get()->write(&wire_)) {
      throw std::runtime_error("Fast DDS DataWriter::write(" +
                               writer_.get()->get_topic()->get_name() + ") failed");
    }
    detail::count_write();
  }

  std::size_t matched_readers() override {
    fdds::PublicationMatchedStatus status;
    if (writer_.get()->get_publication_matched_status(status) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS get_publication_matched_status failed");
    }
    return static_cast<std::size_t>(status.current_count);
  }

  bool wait_for_readers(std::size_t count, std::chrono::nanoseconds timeout) override {
    return matched_.wait_until([&] { return matched_readers() >= count; }, timeout);
  }

  std::optional<std::vector<Source>> matched_sources() override { return matches_.set.sources(); }

  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) override {
    return writer_.get()->wait_for_acknowledgments(fastdds::to_duration(timeout)) ==
           ReturnCode_t::RETCODE_OK;
  }

 private:
  static fdds::DataWriterQos qos(const fastdds::Publisher& publisher, const EndpointQos& o) {
    fdds::DataWriterQos q = fastdds::reliable_keep_all_writer_qos(publisher, kMaxBlocking);
    make_durable(q.durability(), q.history(), o, true);
    if (o.lease.count() > 0) {
      // Asserted every quarter lease, so that a reader sees it lost at most a lease after the
      // last assertion, which is at most a quarter lease before the process stopped.
      q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
      q.liveliness().lease_duration = fastdds::to_duration(o.lease);
      q.liveliness().announcement_period = fastdds::to_duration(o.lease / 4);
    }
    auto& r = q.resource_limits();  // a KEEP_LAST depth must fit the samples per instance
    if (o.depth > r.max_samples_per_instance) {
      r.max_samples_per_instance = o.depth;
      r.max_samples = r.max_instances * o.depth;
    }
    return q;
  }
  WriterMatches matches_;  // outlives the writer
  fastdds::Writer writer_;
  StatusWaiter matched_;
  typename Tr::Wire wire_;
};

template <class T>
class FastDdsReader final : public Reader<T> {
 public:
  using Tr = fastdds::Traits<T>;
  FastDdsReader(std::shared_ptr<fastdds::Subscriber> subscriber,
                std::shared_ptr<fastdds::Topic> topic, const EndpointQos& o,
                std::shared_ptr<const DroppedParticipants> dropped)
      : dropped_(std::move(dropped)),
        reader_(subscriber, std::move(topic), qos(*subscriber, o), &matches_),
        matched_(reader_.get()->get_statuscondition(), fdds::StatusMask::subscription_matched()) {}

  std::size_t take_from(std::vector<T>& out, std::vector<Source>* from,
                        std::chrono::nanoseconds timeout) override {
    const detail::IoSpan span(detail::IoSpan::Take);
    if (reader_.get()->get_unread_count() == 0 &&
        !reader_.get()->wait_for_unread_message(fastdds::to_duration(timeout))) {
      detail::count_take(0);
      return 0;
    }
    std::size_t taken = 0;
    fdds::SampleInfo info;
    while (reader_.get()->take_next_sample(&wire_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (from != nullptr) {
        // Fast DDS's publication handle is the writer's GUID: its prefix is the participant's.
        Source s;
        for (std::size_t i = 0; i < s.prefix.size(); ++i)
          s.prefix[i] = info.publication_handle.value[i];
        from->push_back(s);
      }
      out.push_back(Tr::from_wire(wire_));
      ++taken;
    }
    detail::count_take(taken);
    return taken;
  }

  std::size_t matched_writers() override {
    fdds::SubscriptionMatchedStatus status;
    if (reader_.get()->get_subscription_matched_status(status) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS get_subscription_matched_status failed");
    }
    return static_cast<std::size_t>(status.current_count);
  }

  bool wait_for_writers(std::size_t count, std::chrono::nanoseconds timeout) override {
    return matched_.wait_until([&] { return matched_writers() >= count; }, timeout);
  }

  std::optional<std::vector<Source>> matched_sources() override { return matches_.set.sources(); }

  // The vendor's status, and the participants of matched writers that Fast DDS dropped at
  // their participant lease (DroppedParticipants: in 2.9 the writers' own lease is not seen
  // to expire while another participant is alive) as not alive, until matched again. `last`
  // is whichever changed last, as this reader saw it.
  WriterLiveliness liveliness() override {
    fdds::LivelinessChangedStatus status;
    if (reader_.get()->get_liveliness_changed_status(status) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("Fast DDS get_liveliness_changed_status failed");
    if (status.alive_count_change != 0 || status.not_alive_count_change != 0 || !last_.known())
      // The publication handle is the writer's GUID: its prefix is the participant's.
      for (std::size_t i = 0; i < last_.prefix.size(); ++i)
        last_.prefix[i] = status.last_publication_handle.value[i];
    for (const Source& p : dropped_->since(dropped_seen_))
      if (matches_.set.ever(p)) {
        lost_.insert(p);
        last_ = p;
      }
    WriterLiveliness l{static_cast<std::size_t>(status.alive_count),
                       static_cast<std::size_t>(status.not_alive_count), last_};
    for (const Source& p : lost_)
      if (!matches_.set.now(p)) ++l.not_alive;
    return l;
  }

 private:
  static fdds::DataReaderQos qos(const fastdds::Subscriber& subscriber, const EndpointQos& o) {
    fdds::DataReaderQos q = fastdds::reliable_keep_all_reader_qos(subscriber);
    make_durable(q.durability(), q.history(), o, false);
    // At most kReaderSamples not taken per instance (transport.hpp); Fast DDS refuses a total
    // below max_instances x max_samples_per_instance.
    q.resource_limits().max_samples_per_instance = o.samples;
    q.resource_limits().max_samples = q.resource_limits().max_instances * o.samples;
    // Fast DDS tracks a matched writer's liveliness by the reader's requested lease, and only
    // with one (it matches writers offering as much).
    if (o.lease.count() > 0) {
      q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
      q.liveliness().lease_duration = fastdds::to_duration(o.lease);
    }
    return q;
  }
  std::shared_ptr<const DroppedParticipants> dropped_;
  std::size_t dropped_seen_ = 0;
  std::set<Source> lost_;  // matched participants dropped
  Source last_;
  ReaderMatches matches_;  // outlives the reader
  fastdds::Reader reader_;
  StatusWaiter matched_;
  typename Tr::Wire wire_;
};

// A participant of the default profile, with the DDS Security properties of the builtin
// plugins (PropertyPolicy) when `sec` is enabled, and `lease` as its DDSI participant lease
// when not zero; the listener records the participants dropped in `dropped`. Fast DDS reads
// "file://" URIs (PKIDH.cpp), Cyclone "file:" ones.
std::shared_ptr<fastdds::Participant> make_participant_of(
    std::uint32_t domain_id, const Security& sec, std::chrono::nanoseconds lease,
    const std::shared_ptr<DroppedParticipants>& dropped) {
  // The default QoS is the profile's (config/fastdds-*.xml) only once the factory has loaded
  // its profiles, which create_participant would do too late for a QoS passed to it: before,
  // it is Fast DDS's built-in default (every interface, shared memory, multicast discovery).
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (factory->load_profiles() != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("Fast DDS: cannot load the XML profiles");
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  if (lease.count() > 0) {
    // A remote participant drops this one when it heard nothing from it for `lease`. Any
    // message asserts it (MessageReceiver), the writers' liveliness messages among them (every
    // quarter lease), and the announcements, which Fast DDS requires more often than the
    // lease: every half lease, unless the profile's period (3 s by default) is shorter.
    auto& d = qos.wire_protocol().builtin.discovery_config;
    d.leaseDuration = fastdds::to_duration(lease);
    const auto half = fastdds::to_duration(lease / 2);
    if (half < d.leaseDuration_announcementperiod) d.leaseDuration_announcementperiod = half;
  }
  if (sec.enabled()) {
    auto& p = qos.properties().properties();
    const auto set = [&](const std::string& name, const std::string& value) {
      p.emplace_back(name, value);
    };
    set("dds.sec.auth.plugin", "builtin.PKI-DH");
    set("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + sec.identity_ca);
    // Its own certificate (Security: the subject that makes its GUID higher than any Cyclone
    // participant's of the run, so that the Cyclone side begins the handshake).
    const std::string& cert = sec.identity_certificate_fastdds.empty()
                                  ? sec.identity_certificate
                                  : sec.identity_certificate_fastdds;
    set("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + cert);
    set("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + sec.private_key);
    set("dds.sec.access.plugin", "builtin.Access-Permissions");
    set("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + sec.permissions_ca);
    set("dds.sec.access.builtin.Access-Permissions.governance", "file://" + sec.governance);
    set("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + sec.permissions);
    set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  return std::make_shared<fastdds::Participant>(domain_id, qos,
                                                std::make_unique<ParticipantEvents>(dropped));
}

class FastDdsParticipant final : public ParticipantOf<FastDdsParticipant> {
 public:
  FastDdsParticipant(std::uint32_t domain_id, const Security& sec, std::chrono::nanoseconds lease)
      : ParticipantOf(Vendor::FastDds, domain_id),
        dropped_(std::make_shared<DroppedParticipants>()),
        participant_(make_participant_of(domain_id, sec, lease, dropped_)),
        publisher_(std::make_shared<fastdds::Publisher>(participant_)),
        subscriber_(std::make_shared<fastdds::Subscriber>(participant_)) {
    const auto& prefix = participant_->get()->guid().guidPrefix;
    std::memcpy(id_.prefix.data(), prefix.value, id_.prefix.size());
  }
  Source id() const override { return id_; }

 private:
  friend class ParticipantOf<FastDdsParticipant>;
  template <class T>
  std::unique_ptr<Writer<T>> writer_of(const std::string& topic, const EndpointQos& qos) {
    return std::make_unique<FastDdsWriter<T>>(publisher_, typed_topic<T>(topic), qos);
  }
  template <class T>
  std::unique_ptr<Reader<T>> reader_of(const std::string& topic, const EndpointQos& qos) {
    return std::make_unique<FastDdsReader<T>>(subscriber_, typed_topic<T>(topic), qos, dropped_);
  }

  template <class T>
  std::shared_ptr<fastdds::Topic> typed_topic(const std::string& name) {
    fdds::TypeSupport type(new typename fastdds::Traits<T>::PubSub());
    participant_->register_type(type);
    return fastdds::Participant::topic(participant_, name, type.get_type_name());
  }

  std::shared_ptr<DroppedParticipants> dropped_;
  std::shared_ptr<fastdds::Participant> participant_;
  std::shared_ptr<fastdds::Publisher> publisher_;
  std::shared_ptr<fastdds::Subscriber> subscriber_;
  Source id_;
};

}  // namespace

std::unique_ptr<Participant> make_fastdds_participant(std::uint32_t domain_id,
                                                      const Security& security,
                                                      std::chrono::nanoseconds lease) {
  return std::make_unique<FastDdsParticipant>(domain_id, security, lease);
}

}  // namespace scole::dds
