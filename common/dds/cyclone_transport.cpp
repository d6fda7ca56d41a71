// Cyclone DDS (C API) implementation of the transport facade.
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/dds/cyclone_entities.hpp"
#include "common/dds/sample_wait.hpp"
#include "common/dds/vendor_factories.hpp"
#include "idl/cyclone/scole.h"
#include "idl/cyclone_traits.hpp"

namespace scole::dds {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::chrono::seconds kMaxBlocking{5};
constexpr std::size_t kTakeBatch = 64;

// QoS of an endpoint: RELIABLE KEEP_ALL VOLATILE, or durable: TRANSIENT_LOCAL; a writer keeps the
// last sample per instance (KEEP_LAST 1, with the durability_service history Cyclone keeps for late
// joiners set to the same depth); a reader keeps everything it receives (KEEP_ALL), so a burst of
// samples on one instance, bad ones included, never overwrites one not yet taken.
cyclone::Qos typed_qos(const EndpointQos& o, bool writer) {
  cyclone::Qos qos = cyclone::reliable_keep_all_qos(kMaxBlocking);
  if (writer && o.depth > 0 && !o.transient_local)
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, o.depth);
  if (o.transient_local) {
    dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
    if (writer) dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_durability_service(qos.get(), 0, DDS_HISTORY_KEEP_LAST, 1, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  // A reader holds at most o.samples samples not taken (kReaderSamples, transport.hpp).
  // No max_instances: a full Cyclone 0.10 reader holds back every later sample until it has
  // room, and an outsider's live instances never make room (its writer keeps them).
  if (!writer) dds_qset_resource_limits(qos.get(), o.samples, DDS_LENGTH_UNLIMITED, o.samples);
  // A writer offers the lease; a reader requests it (it matches writers offering as much).
  if (o.lease.count() > 0)
    dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, cyclone::to_duration(o.lease));
  return qos;
}

// The instance handles of the endpoints `entity` matched (dds_get_matched_subscriptions or
// dds_get_matched_publications).
std::vector<dds_instance_handle_t> matched_handles(
    dds_entity_t entity, dds_return_t (*list)(dds_entity_t, dds_instance_handle_t*, size_t)) {
  std::vector<dds_instance_handle_t> h(16);
  for (;;) {
    const dds_return_t n = cyclone::check(list(entity, h.data(), h.size()), "matched endpoints");
    if (static_cast<std::size_t>(n) <= h.size()) {
      h.resize(static_cast<std::size_t>(n));
      return h;
    }
    h.resize(static_cast<std::size_t>(n));
  }
}

template <class T>
class CycloneWriter final : public Writer<T> {
 public:
  using Tr = cyclone::Traits<T>;
  CycloneWriter(const std::shared_ptr<cyclone::Participant>& participant,
                const std::string& topic_name, const EndpointQos& o)
      : writer_(std::make_shared<cyclone::Topic>(participant, Tr::desc(), topic_name),
                typed_qos(o, true).get()),
        waitset_(*participant) {
    cyclone::check(dds_set_status_mask(writer_.get(), DDS_PUBLICATION_MATCHED_STATUS),
                   "dds_set_status_mask(writer)");
    waitset_.attach(writer_.get());
  }

  void write(const T& sample) override {
    const detail::IoSpan span(detail::IoSpan::Write);
    typename Tr::Wire wire{};
    typename Tr::Lending lending;
    Tr::to_wire(sample, wire, lending);
    cyclone::check(dds_write(writer_.get(), &wire),
                   std::string("dds_write(") + Tr::desc().m_typename + ")");
    detail::count_write();
  }

  std::size_t matched_readers() override {
    dds_publication_matched_status_t status{};
    cyclone::check(dds_get_publication_matched_status(writer_.get(), &status),
                   "dds_get_publication_matched_status");
    return status.current_count;
  }

  bool wait_for_readers(std::size_t count, std::chrono::nanoseconds timeout) override {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      if (matched_readers() >= count) return true;
      const auto left = deadline - Clock::now();
      if (left <= Clock::duration::zero()) return false;
      waitset_.wait(left);
    }
  }

  std::optional<std::vector<Source>> matched_sources() override {
    std::vector<Source> out;
    for (dds_instance_handle_t h : matched_handles(writer_.get(), dds_get_matched_subscriptions)) {
      auto it = sources_.find(h);
      if (it == sources_.end()) {
        dds_builtintopic_endpoint_t* ep = dds_get_matched_subscription_data(writer_.get(), h);
        if (ep == nullptr) continue;  // unmatched meanwhile
        Source s;
        std::memcpy(s.prefix.data(), ep->participant_key.v, s.prefix.size());
        dds_builtintopic_free_endpoint(ep);
        it = sources_.emplace(h, s).first;
      }
      out.push_back(it->second);
    }
    return out;
  }

  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) override {
    const dds_return_t ret = dds_wait_for_acks(writer_.get(), cyclone::to_duration(timeout));
    if (ret == DDS_RETCODE_TIMEOUT) return false;
    cyclone::check(ret, "dds_wait_for_acks");
    return true;
  }

 private:
  cyclone::Writer writer_;
  cyclone::WaitSet waitset_;
  std::map<dds_instance_handle_t, Source> sources_;
};

template <class T>
class CycloneReader final : public Reader<T>, public SampleWait {
 public:
  using Tr = cyclone::Traits<T>;
  CycloneReader(const std::shared_ptr<cyclone::Participant>& participant,
                const std::string& topic_name, const EndpointQos& o)
      : reader_(std::make_shared<cyclone::Topic>(participant, Tr::desc(), topic_name),
                typed_qos(o, false).get()),
        data_condition_(dds_create_readcondition(reader_.get(), DDS_ANY_STATE),
                        "dds_create_readcondition"),
        data_waitset_(*participant),
        match_waitset_(*participant) {
    data_waitset_.attach(data_condition_.get());
    cyclone::check(dds_set_status_mask(reader_.get(), DDS_SUBSCRIPTION_MATCHED_STATUS),
                   "dds_set_status_mask(reader)");
    match_waitset_.attach(reader_.get());
  }

  ~CycloneReader() override {
    // Waits for a listener call in progress, before the members it uses go.
    if (counting_) dds_set_listener(reader_.get(), nullptr);
  }

  // The samples are counted as they come by a data-available listener (on Cyclone's receive
  // thread), set at the first call: it only reads (a dds_write there stalled Cyclone 0.10) and
  // wakes the waiting thread once `count` are in.
  bool wait_for_samples(std::size_t count, std::chrono::nanoseconds timeout) override {
    if (!counting_) {
      dds_listener_t* l = dds_create_listener(this);
      dds_lset_data_available(l, &CycloneReader::on_data);
      const dds_return_t r = dds_set_listener(reader_.get(), l);
      dds_delete_listener(l);
      cyclone::check(r, "dds_set_listener");
      counting_ = true;
      const std::size_t before = unread();  // in before the listener was
      std::lock_guard<std::mutex> lock(arrived_mutex_);
      arrived_ += before;
    }
    std::unique_lock<std::mutex> lock(arrived_mutex_);
    wanted_ = count;
    const bool got = arrived_cv_.wait_for(lock, timeout, [&] { return arrived_ >= count; });
    arrived_ = 0;  // the caller takes every sample in now
    wanted_ = std::numeric_limits<std::size_t>::max();
    return got;
  }

  std::size_t take_from(std::vector<T>& out, std::vector<Source>* from,
                        std::chrono::nanoseconds timeout) override {
    const detail::IoSpan span(detail::IoSpan::Take);
    if (closed_) {
      detail::count_take(0);
      return 0;
    }
    if (data_waitset_.wait(timeout) == 0) {
      detail::count_take(0);
      return 0;
    }
    std::size_t taken = 0;
    for (;;) {
      std::array<void*, kTakeBatch> loaned{};
      std::array<dds_sample_info_t, kTakeBatch> infos{};
      const dds_return_t n = cyclone::check(
          dds_take(reader_.get(), loaned.data(), infos.data(), kTakeBatch, kTakeBatch), "dds_take");
      for (dds_return_t i = 0; i < n; ++i) {
        const dds_sample_info_t& info = infos[static_cast<std::size_t>(i)];
        if (!info.valid_data) continue;
        if (from != nullptr) from->push_back(source_of(info.publication_handle));
        out.push_back(Tr::from_wire(
            *static_cast<const typename Tr::Wire*>(loaned[static_cast<std::size_t>(i)])));
        ++taken;
      }
      if (n > 0)
        cyclone::check(dds_return_loan(reader_.get(), loaned.data(), n), "dds_return_loan");
      if (static_cast<std::size_t>(n) < kTakeBatch) {
        detail::count_take(taken);
        return taken;
      }
    }
  }

  // The participant of a matched writer, looked up once per writer.
  Source source_of(dds_instance_handle_t publication) {
    auto it = sources_.find(publication);
    if (it != sources_.end()) return it->second;
    Source s;
    if (dds_builtintopic_endpoint_t* ep =
            dds_get_matched_publication_data(reader_.get(), publication)) {
      std::memcpy(s.prefix.data(), ep->participant_key.v, s.prefix.size());
      dds_builtintopic_free_endpoint(ep);
      sources_.emplace(publication, s);  // unknown ones are asked again next time
    }
    return s;
  }

  // The vendor's reader goes (with its condition and waitsets); what it held is freed.
  void close() override {
    if (closed_) return;
    if (counting_) dds_set_listener(reader_.get(), nullptr);
    counting_ = false;
    match_waitset_.reset();
    data_waitset_.reset();
    data_condition_.reset();
    reader_.reset();
    closed_ = true;
  }

  std::size_t matched_writers() override {
    if (closed_) return 0;
    dds_subscription_matched_status_t status{};
    cyclone::check(dds_get_subscription_matched_status(reader_.get(), &status),
                   "dds_get_subscription_matched_status");
    return status.current_count;
  }

  bool wait_for_writers(std::size_t count, std::chrono::nanoseconds timeout) override {
    if (closed_) return count == 0;
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      if (matched_writers() >= count) return true;
      const auto left = deadline - Clock::now();
      if (left <= Clock::duration::zero()) return false;
      match_waitset_.wait(left);
    }
  }

  std::optional<std::vector<Source>> matched_sources() override {
    std::vector<Source> out;
    if (closed_) return out;
    for (dds_instance_handle_t h : matched_handles(reader_.get(), dds_get_matched_publications)) {
      const Source s = source_of(h);
      if (s.known()) out.push_back(s);
    }
    return out;
  }

  WriterLiveliness liveliness() override {
    if (closed_) return {};
    dds_liveliness_changed_status_t status{};
    cyclone::check(dds_get_liveliness_changed_status(reader_.get(), &status),
                   "dds_get_liveliness_changed_status");
    WriterLiveliness l{status.alive_count, status.not_alive_count, {}};
    if (status.last_publication_handle != 0) l.last = source_of(status.last_publication_handle);
    return l;
  }

 private:
  // Counts the samples not seen before (marking them read: take_from takes any state).
  std::size_t unread() {
    std::size_t n = 0;
    for (;;) {
      std::array<void*, kTakeBatch> loaned{};
      std::array<dds_sample_info_t, kTakeBatch> infos{};
      const dds_return_t r =
          dds_read_mask(reader_.get(), loaned.data(), infos.data(), kTakeBatch, kTakeBatch,
                        DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE);
      if (r <= 0) return n;
      for (dds_return_t i = 0; i < r; ++i)
        if (infos[static_cast<std::size_t>(i)].valid_data) ++n;
      dds_return_loan(reader_.get(), loaned.data(), r);
      if (static_cast<std::size_t>(r) < kTakeBatch) return n;
    }
  }

  static void on_data(dds_entity_t, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    const std::size_t n = self->unread();
    if (n == 0) return;
    std::lock_guard<std::mutex> lock(self->arrived_mutex_);
    self->arrived_ += n;
    if (self->arrived_ >= self->wanted_) self->arrived_cv_.notify_one();
  }

  cyclone::Reader reader_;
  cyclone::Entity data_condition_;
  cyclone::WaitSet data_waitset_;
  cyclone::WaitSet match_waitset_;
  std::map<dds_instance_handle_t, Source> sources_;
  // wait_for_samples: the listener is set, the samples counted since the last wait, and how
  // many the waiting thread wants (none waits: the largest size_t).
  bool counting_ = false;
  bool closed_ = false;
  std::mutex arrived_mutex_;
  std::condition_variable arrived_cv_;
  std::size_t arrived_ = 0;
  std::size_t wanted_ = std::numeric_limits<std::size_t>::max();
};

// Where Cyclone's builtin security plugins are (Debian: libddsc0debian/ beside libddsc): the
// environment variable SCOLE_CYCLONE_SECURITY_DIR if set, else the directory CMake found.
std::string plugin_path(const char* name) {
  const char* env = std::getenv("SCOLE_CYCLONE_SECURITY_DIR");
  const std::string dir = env && *env ? env : SCOLE_CYCLONE_SECURITY_DIR;
  return dir + "/lib" + name + ".so";
}

// The participant QoS: the lease (Cyclone's participant liveliness QoS is the DDSI
// participant lease it announces; zero: Discovery/LeaseDuration, 10 s) and DDS Security (the
// property names of dds_security_api_defs.h).
cyclone::Qos participant_qos(const Security& sec, std::chrono::nanoseconds lease) {
  cyclone::Qos qos = cyclone::make_qos();
  if (lease.count() > 0)
    dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, cyclone::to_duration(lease));
  if (!sec.enabled()) return qos;
  const auto set = [&](const char* name, const std::string& value) {
    dds_qset_prop(qos.get(), name, value.c_str());
  };
  set("dds.sec.auth.library.path", plugin_path("dds_security_auth"));
  set("dds.sec.auth.library.init", "init_authentication");
  set("dds.sec.auth.library.finalize", "finalize_authentication");
  set("dds.sec.auth.identity_ca", "file:" + sec.identity_ca);
  set("dds.sec.auth.identity_certificate", "file:" + sec.identity_certificate);
  set("dds.sec.auth.private_key", "file:" + sec.private_key);
  set("dds.sec.access.library.path", plugin_path("dds_security_ac"));
  set("dds.sec.access.library.init", "init_access_control");
  set("dds.sec.access.library.finalize", "finalize_access_control");
  set("dds.sec.access.permissions_ca", "file:" + sec.permissions_ca);
  set("dds.sec.access.governance", "file:" + sec.governance);
  set("dds.sec.access.permissions", "file:" + sec.permissions);
  set("dds.sec.crypto.library.path", plugin_path("dds_security_crypto"));
  set("dds.sec.crypto.library.init", "init_crypto");
  set("dds.sec.crypto.library.finalize", "finalize_crypto");
  return qos;
}

class CycloneParticipant final : public ParticipantOf<CycloneParticipant> {
 public:
  CycloneParticipant(std::uint32_t domain_id, const Security& sec, std::chrono::nanoseconds lease)
      : ParticipantOf(Vendor::Cyclone, domain_id),
        participant_(std::make_shared<cyclone::Participant>(static_cast<dds_domainid_t>(domain_id),
                                                            participant_qos(sec, lease).get())) {
    dds_guid_t guid{};
    cyclone::check(dds_get_guid(participant_->get(), &guid), "dds_get_guid(participant)");
    std::memcpy(id_.prefix.data(), guid.v, id_.prefix.size());
  }
  Source id() const override { return id_; }

 private:
  friend class ParticipantOf<CycloneParticipant>;
  template <class T>
  std::unique_ptr<Writer<T>> writer_of(const std::string& topic, const EndpointQos& qos) {
    return std::make_unique<CycloneWriter<T>>(participant_, topic, qos);
  }
  template <class T>
  std::unique_ptr<Reader<T>> reader_of(const std::string& topic, const EndpointQos& qos) {
    return std::make_unique<CycloneReader<T>>(participant_, topic, qos);
  }

  std::shared_ptr<cyclone::Participant> participant_;
  Source id_;
};

}  // namespace

std::unique_ptr<Participant> make_cyclone_participant(std::uint32_t domain_id,
                                                      const Security& security,
                                                      std::chrono::nanoseconds lease) {
  return std::make_unique<CycloneParticipant>(domain_id, security, lease);
}

}  // namespace scole::dds
