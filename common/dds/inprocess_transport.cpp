// In-process implementation of the transport facade: an in-memory bus per domain id, for unit
// tests and single-process runs. Same contract as the DDS vendors (dds/transport.hpp):
// - a reader matches every writer of the same topic name and sample type in the same domain
//   (in this process), whichever participant made them; a TRANSIENT_LOCAL reader matches only
//   TRANSIENT_LOCAL writers (DDS's requested-vs-offered rule);
// - RELIABLE KEEP_ALL: write() copies the sample into the FIFO of every matched reader, so a
//   reader takes the samples of one writer in the order written;
// - EndpointQos::transient_local: the writer keeps the last sample per key (key_of), and a
//   TRANSIENT_LOCAL reader made later gets those on creation (in key order per writer);
// - wait_for_acknowledgments() is true at once (delivery is done when write() returns).
//
// Locks: the bus mutex guards the topic table and every match (count and lists), and is taken
// only to make, destroy or inspect matches. write() takes its writer's mutex, then each
// matched reader queue's mutex; take() takes only its queue's mutex (and no lock at all when
// polling an empty queue). Order, where nested: bus, writer, queue.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <typeindex>
#include <utility>
#include <vector>

#include "common/dds/transport.hpp"
#include "common/dds/vendor_factories.hpp"

namespace scole::dds {
namespace {

// A timeout long enough to mean "forever" that still fits steady_clock::now() + timeout.
std::chrono::nanoseconds bounded(std::chrono::nanoseconds timeout) {
  constexpr std::chrono::nanoseconds kLongest = std::chrono::hours(24 * 365);
  return std::min(timeout, kLongest);
}

// One reader's FIFO.
template <class T>
class Queue {
 public:
  void push(const T& sample, const Source& from) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      from_.push_back(from);
      if (pool_.empty()) {
        items_.push_back(sample);
      } else {
        // Into the storage of a sample handed back: no allocation when the sizes repeat.
        items_.push_back(std::move(pool_.back()));
        pool_.pop_back();
        items_.back() = sample;
      }
      size_.store(items_.size(), std::memory_order_release);
    }
    ready_.notify_one();
  }

  void give_back(T&& sample) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pool_.size() < kPool) pool_.push_back(std::move(sample));
  }

  std::size_t take(std::vector<T>& out, std::vector<Source>* from,
                   std::chrono::nanoseconds timeout) {
    if (timeout <= std::chrono::nanoseconds::zero()) {
      if (size_.load(std::memory_order_acquire) == 0) return 0;
      std::lock_guard<std::mutex> lock(mutex_);
      return drain(out, from);
    }
    std::unique_lock<std::mutex> lock(mutex_);
    if (!ready_.wait_for(lock, bounded(timeout), [&] { return !items_.empty(); })) return 0;
    return drain(out, from);
  }

 private:
  // Moves every sample out; items_ keeps its capacity, so the next pushes do not allocate.
  std::size_t drain(std::vector<T>& out, std::vector<Source>* from) {
    const std::size_t n = items_.size();
    for (T& s : items_) out.push_back(std::move(s));
    if (from != nullptr) from->insert(from->end(), from_.begin(), from_.end());
    items_.clear();
    from_.clear();
    size_.store(0, std::memory_order_release);
    return n;
  }

  static constexpr std::size_t kPool = 4;  // samples handed back, kept for reuse
  std::mutex mutex_;
  std::condition_variable ready_;
  std::vector<T> items_;
  std::vector<Source> from_;  // the writer's participant of each item
  std::vector<T> pool_;
  std::atomic<std::size_t> size_{0};
};

template <class T>
class InProcessWriter;
template <class T>
class InProcessReader;

// The writers and readers of one (topic name, sample type) in one domain; guarded by the bus.
template <class T>
struct TopicEntities {
  std::vector<InProcessWriter<T>*> writers;
  std::vector<InProcessReader<T>*> readers;
};

// Everything of one domain id in this process.
struct Bus {
  std::mutex mutex;
  std::condition_variable matches_changed;
  std::map<std::pair<std::string, std::type_index>, std::shared_ptr<void>> topics;

  template <class T>
  std::shared_ptr<TopicEntities<T>> topic(const std::string& name) {
    auto& slot = topics[{name, std::type_index(typeid(T))}];
    if (!slot) slot = std::make_shared<TopicEntities<T>>();
    return std::static_pointer_cast<TopicEntities<T>>(slot);
  }
};

// Waits on the bus until `reached` holds (called with the bus lock) or the timeout passes.
template <class Predicate>
bool wait_on_bus(Bus& bus, std::chrono::nanoseconds timeout, Predicate reached) {
  std::unique_lock<std::mutex> lock(bus.mutex);
  return bus.matches_changed.wait_for(lock, bounded(timeout), reached);
}

// DDS's requested-vs-offered durability: a durable reader needs a durable writer.
bool compatible(const EndpointQos& writer, const EndpointQos& reader) {
  return writer.transient_local || !reader.transient_local;
}

template <class T>
class InProcessWriter final : public Writer<T> {
 public:
  InProcessWriter(std::shared_ptr<Bus> bus, const std::string& topic, const EndpointQos& qos,
                  const Source& from)
      : bus_(std::move(bus)), qos_(qos), from_(from) {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    topic_ = bus_->topic<T>(topic);
    topic_->writers.push_back(this);
    for (InProcessReader<T>* r : topic_->readers) {
      if (compatible(qos_, r->qos())) {
        attach(r->queue());
        r->matched_one();
      }
    }
    bus_->matches_changed.notify_all();
  }

  ~InProcessWriter() override {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    auto& ws = topic_->writers;
    ws.erase(std::find(ws.begin(), ws.end(), this));
    for (InProcessReader<T>* r : topic_->readers) {
      if (compatible(qos_, r->qos())) r->unmatched_one();
    }
    bus_->matches_changed.notify_all();
  }

  void write(const T& sample) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (qos_.transient_local) {
      auto [it, inserted] = history_.try_emplace(key_of(sample), sample);
      if (!inserted) it->second = sample;
    }
    for (const auto& q : queues_) q->push(sample, from_);
  }

  std::size_t matched_readers() override {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    return matched_;
  }

  bool wait_for_readers(std::size_t count, std::chrono::nanoseconds timeout) override {
    return wait_on_bus(*bus_, timeout, [&] { return matched_ >= count; });
  }

  bool wait_for_acknowledgments(std::chrono::nanoseconds) override { return true; }

  // Bus side, with the bus lock held.
  const EndpointQos& qos() const { return qos_; }
  // A new match; a durable reader's queue first gets the last sample of every key.
  void attach(const std::shared_ptr<Queue<T>>& queue, bool durable_reader = false) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (durable_reader) {
      for (const auto& [key, sample] : history_) queue->push(sample, from_);
    }
    queues_.push_back(queue);
    ++matched_;
  }
  void detach(const Queue<T>* queue) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = std::find_if(queues_.begin(), queues_.end(),
                           [&](const auto& q) { return q.get() == queue; });
    if (it != queues_.end()) {
      queues_.erase(it);
      --matched_;
    }
  }

 private:
  std::shared_ptr<Bus> bus_;
  std::shared_ptr<TopicEntities<T>> topic_;  // guarded by the bus
  const EndpointQos qos_;
  const Source from_;
  std::size_t matched_ = 0;  // guarded by the bus
  std::mutex mutex_;         // guards queues_ and history_
  std::vector<std::shared_ptr<Queue<T>>> queues_;
  std::map<std::string, T> history_;  // last sample per key, if transient_local
};

template <class T>
class InProcessReader final : public Reader<T> {
 public:
  InProcessReader(std::shared_ptr<Bus> bus, const std::string& topic, const EndpointQos& qos)
      : bus_(std::move(bus)), qos_(qos), queue_(std::make_shared<Queue<T>>()) {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    topic_ = bus_->topic<T>(topic);
    topic_->readers.push_back(this);
    for (InProcessWriter<T>* w : topic_->writers) {
      if (compatible(w->qos(), qos_)) {
        w->attach(queue_, qos_.transient_local);
        ++matched_;
      }
    }
    bus_->matches_changed.notify_all();
  }

  ~InProcessReader() override {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    auto& rs = topic_->readers;
    rs.erase(std::find(rs.begin(), rs.end(), this));
    for (InProcessWriter<T>* w : topic_->writers) w->detach(queue_.get());
    bus_->matches_changed.notify_all();
  }

  std::size_t take_from(std::vector<T>& out, std::vector<Source>* from,
                        std::chrono::nanoseconds timeout) override {
    return queue_->take(out, from, timeout);
  }
  void give_back(T&& sample) override { queue_->give_back(std::move(sample)); }

  std::size_t matched_writers() override {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    return matched_;
  }

  bool wait_for_writers(std::size_t count, std::chrono::nanoseconds timeout) override {
    return wait_on_bus(*bus_, timeout, [&] { return matched_ >= count; });
  }

  // Bus side, with the bus lock held.
  const EndpointQos& qos() const { return qos_; }
  const std::shared_ptr<Queue<T>>& queue() const { return queue_; }
  void matched_one() { ++matched_; }
  void unmatched_one() { --matched_; }

 private:
  std::shared_ptr<Bus> bus_;
  std::shared_ptr<TopicEntities<T>> topic_;  // guarded by the bus
  const EndpointQos qos_;
  std::size_t matched_ = 0;  // guarded by the bus
  std::shared_ptr<Queue<T>> queue_;
};

// The one registry of the process: domain id -> its bus, alive while any entity uses it.
std::shared_ptr<Bus> bus_of_domain(std::uint32_t domain_id) {
  struct Registry {
    std::mutex mutex;
    std::map<std::uint32_t, std::weak_ptr<Bus>> buses;
  };
  static Registry registry;
  std::lock_guard<std::mutex> lock(registry.mutex);
  std::weak_ptr<Bus>& slot = registry.buses[domain_id];
  std::shared_ptr<Bus> bus = slot.lock();
  if (!bus) {
    bus = std::make_shared<Bus>();
    slot = bus;
  }
  return bus;
}

class InProcessParticipant final : public ParticipantOf<InProcessParticipant> {
 public:
  explicit InProcessParticipant(std::uint32_t domain_id)
      : ParticipantOf(Vendor::InProcess, domain_id), bus_(bus_of_domain(domain_id)) {
    // A number per participant of this process (never reused), big-endian in the last bytes.
    static std::atomic<std::uint64_t> next{1};
    std::uint64_t n = next++;
    for (std::size_t i = id_.prefix.size(); n != 0 && i-- > 0; n >>= 8)
      id_.prefix[i] = static_cast<std::uint8_t>(n & 0xff);
  }
  Source id() const override { return id_; }

 private:
  friend class ParticipantOf<InProcessParticipant>;
  template <class T>
  std::unique_ptr<Writer<T>> writer_of(const std::string& topic, const EndpointQos& qos) {
    return std::make_unique<InProcessWriter<T>>(bus_, topic, qos, id_);
  }
  template <class T>
  std::unique_ptr<Reader<T>> reader_of(const std::string& topic, const EndpointQos& qos) {
    return std::make_unique<InProcessReader<T>>(bus_, topic, qos);
  }

  std::shared_ptr<Bus> bus_;
  Source id_;
};

}  // namespace

std::unique_ptr<Participant> make_inprocess_participant(std::uint32_t domain_id) {
  return std::make_unique<InProcessParticipant>(domain_id);
}

}  // namespace scole::dds
