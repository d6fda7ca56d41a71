// RAII ownership of Fast DDS entities. Internal to the transport layer: include it only from
// vendor .cpp files, never from application code (dds/transport.hpp is the facade).
//
// Fast DDS refuses to delete an entity that still has children, so each wrapper holds a
// shared_ptr to its parent(s): children are always deleted first. None of these may live in
// static storage: the DomainParticipantFactory singleton is gone by then.
#pragma once

#include <chrono>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

namespace scole::dds::fastdds {

namespace fdds = eprosima::fastdds::dds;

inline eprosima::fastrtps::Duration_t to_duration(std::chrono::nanoseconds d) {
  if (d.count() <= 0) {
    return eprosima::fastrtps::Duration_t(0, 0);
  }
  const auto sec = std::chrono::duration_cast<std::chrono::seconds>(d);
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(sec.count()),
                                        static_cast<uint32_t>((d - sec).count()));
}

template <class T>
T* check_created(T* entity, const std::string& what) {
  if (entity == nullptr) {
    throw std::runtime_error(what + " failed (Fast DDS returned null; see its log)");
  }
  return entity;
}

class Topic;

class Participant {
 public:
  // Uses the factory's default participant QoS (the XML default profile once apply_config ran).
  explicit Participant(fdds::DomainId_t domain_id)
      : participant_(
            check_created(fdds::DomainParticipantFactory::get_instance()->create_participant(
                              domain_id, fdds::PARTICIPANT_QOS_DEFAULT),
                          "create_participant(domain " + std::to_string(domain_id) + ")")) {}
  // With a QoS of its own (the default profile's plus the lease and the DDS Security
  // properties), and `listener` (owned, it outlives the participant; may be null) for the
  // discovery callbacks only: with StatusMask::none(), no entity's status goes to it.
  Participant(fdds::DomainId_t domain_id, const fdds::DomainParticipantQos& qos,
              std::unique_ptr<fdds::DomainParticipantListener> listener = nullptr)
      : listener_(std::move(listener)),
        participant_(
            check_created(fdds::DomainParticipantFactory::get_instance()->create_participant(
                              domain_id, qos, listener_.get(), fdds::StatusMask::none()),
                          "create_participant(domain " + std::to_string(domain_id) + ")")) {}
  ~Participant() {
    // Children are gone (each holds a shared_ptr to this); nothing else to delete.
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  fdds::DomainParticipant* get() const { return participant_; }

  // Registers `type` under its own name unless a type of that name already is.
  void register_type(fdds::TypeSupport type) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (participant_->find_type(type.get_type_name()).empty()) {
      if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        throw std::runtime_error("register_type(" + type.get_type_name() + ") failed");
      }
    }
  }

  // Fast DDS allows one Topic object per name and participant: writers and readers of one
  // name share it. `self` must be the shared_ptr owning this participant.
  static std::shared_ptr<Topic> topic(const std::shared_ptr<Participant>& self,
                                      const std::string& name, const std::string& type_name);

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  std::unique_ptr<fdds::DomainParticipantListener> listener_;  // declared first: outlives it
  fdds::DomainParticipant* participant_;
  std::mutex mutex_;
  std::map<std::string, std::weak_ptr<Topic>> topics_;
};

class Topic {
 public:
  Topic(std::shared_ptr<Participant> participant, const std::string& name,
        const std::string& type_name)
      : participant_(std::move(participant)),
        topic_(check_created(
            participant_->get()->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT),
            "create_topic(" + name + ")")) {}
  ~Topic() { participant_->get()->delete_topic(topic_); }
  Topic(const Topic&) = delete;
  Topic& operator=(const Topic&) = delete;

  fdds::Topic* get() const { return topic_; }
  const std::shared_ptr<Participant>& participant() const { return participant_; }

 private:
  std::shared_ptr<Participant> participant_;
  fdds::Topic* topic_;
};

inline std::shared_ptr<Topic> Participant::topic(const std::shared_ptr<Participant>& self,
                                                 const std::string& name,
                                                 const std::string& type_name) {
  std::lock_guard<std::mutex> lock(self->mutex_);
  if (auto existing = self->topics_[name].lock()) {
    return existing;
  }
  auto created = std::make_shared<Topic>(self, name, type_name);
  self->topics_[name] = created;
  return created;
}

class Publisher {
 public:
  explicit Publisher(std::shared_ptr<Participant> participant)
      : participant_(std::move(participant)),
        publisher_(check_created(participant_->get()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT),
                                 "create_publisher")) {}
  ~Publisher() { participant_->get()->delete_publisher(publisher_); }
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  fdds::Publisher* get() const { return publisher_; }

 private:
  std::shared_ptr<Participant> participant_;
  fdds::Publisher* publisher_;
};

class Subscriber {
 public:
  explicit Subscriber(std::shared_ptr<Participant> participant)
      : participant_(std::move(participant)),
        subscriber_(
            check_created(participant_->get()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT),
                          "create_subscriber")) {}
  ~Subscriber() { participant_->get()->delete_subscriber(subscriber_); }
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  fdds::Subscriber* get() const { return subscriber_; }

 private:
  std::shared_ptr<Participant> participant_;
  fdds::Subscriber* subscriber_;
};

// Fast DDS keeps at most 10 instances per endpoint by default: a keyed topic with more (the
// status of 17 processes, the commands of 12 per-node controllers) silently loses the rest.
inline void instance_limits(fdds::ResourceLimitsQosPolicy& r) {
  r.max_instances = 256;
  r.max_samples_per_instance = 400;  // the default
  r.max_samples = r.max_instances * r.max_samples_per_instance;
}

// The writer's QoS starts from the publisher's default (the XML default data_writer profile:
// heartbeat period) and is then made RELIABLE, KEEP_ALL, VOLATILE, with room for 256 instances.
inline fdds::DataWriterQos reliable_keep_all_writer_qos(const Publisher& publisher,
                                                        std::chrono::nanoseconds max_blocking) {
  fdds::DataWriterQos qos = publisher.get()->get_default_datawriter_qos();
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.reliability().max_blocking_time = to_duration(max_blocking);
  qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;  // Fast DDS defaults to TRANSIENT_LOCAL
  instance_limits(qos.resource_limits());
  return qos;
}

inline fdds::DataReaderQos reliable_keep_all_reader_qos(const Subscriber& subscriber) {
  fdds::DataReaderQos qos = subscriber.get()->get_default_datareader_qos();
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;  // Fast DDS defaults to BEST_EFFORT
  qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  instance_limits(qos.resource_limits());
  return qos;
}

class Writer {
 public:
  // `listener` (not owned; it must outlive the writer): its on_publication_matched.
  Writer(std::shared_ptr<Publisher> publisher, std::shared_ptr<Topic> topic,
         const fdds::DataWriterQos& qos, fdds::DataWriterListener* listener = nullptr)
      : publisher_(std::move(publisher)),
        topic_(std::move(topic)),
        writer_(check_created(
            publisher_->get()->create_datawriter(
                topic_->get(), qos, listener,
                listener ? fdds::StatusMask::publication_matched() : fdds::StatusMask::none()),
            "create_datawriter(" + topic_->get()->get_name() + ")")) {}
  ~Writer() { publisher_->get()->delete_datawriter(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  fdds::DataWriter* get() const { return writer_; }

 private:
  std::shared_ptr<Publisher> publisher_;
  std::shared_ptr<Topic> topic_;
  fdds::DataWriter* writer_;
};

class Reader {
 public:
  // `listener` (not owned; it must outlive the reader): its on_subscription_matched.
  Reader(std::shared_ptr<Subscriber> subscriber, std::shared_ptr<Topic> topic,
         const fdds::DataReaderQos& qos, fdds::DataReaderListener* listener = nullptr)
      : subscriber_(std::move(subscriber)),
        topic_(std::move(topic)),
        reader_(check_created(
            subscriber_->get()->create_datareader(
                topic_->get(), qos, listener,
                listener ? fdds::StatusMask::subscription_matched() : fdds::StatusMask::none()),
            "create_datareader(" + topic_->get()->get_name() + ")")) {}
  ~Reader() { subscriber_->get()->delete_datareader(reader_); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  fdds::DataReader* get() const { return reader_; }

 private:
  std::shared_ptr<Subscriber> subscriber_;
  std::shared_ptr<Topic> topic_;
  fdds::DataReader* reader_;
};

}  // namespace scole::dds::fastdds
