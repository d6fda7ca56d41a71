// RAII ownership of Cyclone DDS C API entities. Internal to the transport layer: include it
// only from vendor .cpp files, never from application code (dds/transport.hpp is the facade).
//
// Cyclone deletes an entity's children with it, but deleting children explicitly first keeps
// shutdown order obvious: a child holds a shared_ptr to its parent, so the parent outlives it.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

namespace scole::dds::cyclone {

// Throws std::runtime_error "<what>: <Cyclone's message>" when `ret` is a negative return code.
inline dds_return_t check(dds_return_t ret, const std::string& what) {
  if (ret < 0) {
    throw std::runtime_error(what + ": " + dds_strretcode(ret));
  }
  return ret;
}

inline dds_duration_t to_duration(std::chrono::nanoseconds d) {
  return d.count() < 0 ? 0 : static_cast<dds_duration_t>(d.count());
}

// Owns one dds_entity_t; dds_delete in the destructor. Move-only.
class Entity {
 public:
  Entity() = default;
  // Takes ownership of `handle`, which is the return value of a dds_create_* call; throws if
  // that call failed.
  Entity(dds_entity_t handle, const std::string& what) : handle_(check(handle, what)) {}
  ~Entity() { reset(); }
  Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = other.handle_;
      other.handle_ = 0;
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t get() const { return handle_; }
  void reset() {
    if (handle_ > 0) {
      dds_delete(handle_);  // an error here (already deleted with its parent) is harmless
    }
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

// Owns a dds_qos_t.
struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;
inline Qos make_qos() { return Qos(dds_create_qos()); }

// RELIABLE (write blocks up to max_blocking), KEEP_ALL, VOLATILE.
inline Qos reliable_keep_all_qos(std::chrono::nanoseconds max_blocking) {
  Qos qos = make_qos();
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, to_duration(max_blocking));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  return qos;
}

class Participant {
 public:
  // `qos`: null for the defaults (the DDS Security properties when given, dds.sec.*).
  explicit Participant(dds_domainid_t domain_id, const dds_qos_t* qos = nullptr)
      : domain_id_(domain_id),
        entity_(dds_create_participant(domain_id, qos, nullptr),
                "dds_create_participant(domain " + std::to_string(domain_id) + ")") {}
  dds_entity_t get() const { return entity_.get(); }
  dds_domainid_t domain_id() const { return domain_id_; }

 private:
  dds_domainid_t domain_id_;
  Entity entity_;
};

class Topic {
 public:
  Topic(std::shared_ptr<Participant> participant, const dds_topic_descriptor_t& descriptor,
        const std::string& name)
      : participant_(std::move(participant)),
        entity_(dds_create_topic(participant_->get(), &descriptor, name.c_str(), nullptr, nullptr),
                "dds_create_topic(" + name + ")") {}
  dds_entity_t get() const { return entity_.get(); }
  const std::shared_ptr<Participant>& participant() const { return participant_; }

 private:
  std::shared_ptr<Participant> participant_;
  Entity entity_;
};

class Writer {
 public:
  Writer(std::shared_ptr<Topic> topic, const dds_qos_t* qos)
      : topic_(std::move(topic)),
        entity_(dds_create_writer(topic_->participant()->get(), topic_->get(), qos, nullptr),
                "dds_create_writer") {}
  dds_entity_t get() const { return entity_.get(); }
  const std::shared_ptr<Topic>& topic() const { return topic_; }

 private:
  std::shared_ptr<Topic> topic_;
  Entity entity_;
};

class Reader {
 public:
  Reader(std::shared_ptr<Topic> topic, const dds_qos_t* qos)
      : topic_(std::move(topic)),
        entity_(dds_create_reader(topic_->participant()->get(), topic_->get(), qos, nullptr),
                "dds_create_reader") {}
  dds_entity_t get() const { return entity_.get(); }
  const std::shared_ptr<Topic>& topic() const { return topic_; }
  // Deletes the reader (what it held with it) before its owner goes.
  void reset() {
    entity_.reset();
    topic_.reset();
  }

 private:
  std::shared_ptr<Topic> topic_;
  Entity entity_;
};

// A waitset of one participant; attached conditions are not owned.
class WaitSet {
 public:
  explicit WaitSet(const Participant& participant)
      : entity_(dds_create_waitset(participant.get()), "dds_create_waitset") {}
  void attach(dds_entity_t condition) {
    check(dds_waitset_attach(entity_.get(), condition, condition), "dds_waitset_attach");
  }
  // Returns the number of triggered conditions, 0 on timeout.
  dds_return_t wait(std::chrono::nanoseconds timeout) {
    return check(dds_waitset_wait(entity_.get(), nullptr, 0, to_duration(timeout)),
                 "dds_waitset_wait");
  }
  void reset() { entity_.reset(); }

 private:
  Entity entity_;
};

}  // namespace scole::dds::cyclone
