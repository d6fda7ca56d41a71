// The node runtime: a component of a run is a Node, a class that declares its ports in one
// block (its constructor) and computes one step at a time; run_node() owns everything else:
// matching, the ready handshake, the grant and input loop with its Waiting reports and
// give-up, and Done/finish. Where a node runs (its own process over Cyclone or Fast DDS, or
// one of several nodes on the in-process bus of `scole run --inprocess`) is the launcher's
// choice, never the node's: the same Runner drives it either way.
//
// A node:
//
//   class MyNode : public lockstep::Node {
//    public:
//     explicit MyNode(lockstep::NodeContext& c) : Node(c) {
//       // topic                         type                      peers  durable
//       in_  = input<dds::MeasurementSample>(kTopicMeasurement, 1, true, validate);
//       out_ = output<dds::CommandSample>(kTopicCommand, 1, true);
//     }
//     Step compute(long long k) override { ...in_->pop(k)...; out_->write(...); return Step::Next;
//     }
//    private:
//     lockstep::Inbox<dds::MeasurementSample>* in_;
//     lockstep::Output<dds::CommandSample>* out_;
//   };
//   int main(int argc, char** argv) {
//     return lockstep::node_main<MyNode>("controller", argc, argv, wiring);  // TopicWriters
//   }
//
// Lifecycle (named states, the runtime's): Starting (ports made; Status Starting written once
// the grant and status endpoints matched: the orchestrator then names the member's
// participant in the grants' roster) -> Ready (every port matched by as many endpoints of the
// run's members as it needs, an outsider's never counting; prepare() done, Status ready
// written) -> Stepping (compute(k) for each step k from
// first_step() to last_step(), each once k is granted and ready_for(k) holds) -> Done (Status
// Done written; waits for the finish grant) | Failed (compute returned Step::Fail: Status
// Failed with the cause; waits for the finish grant) | Retired (compute returned
// Step::Retire: Status Done with the reason; ends at once).
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/lockstep/lockstep.hpp"
#include "common/lockstep/record_batch.hpp"

namespace scole::lockstep {

// A typed output port: one writer and the readers it must match before the node is ready;
// when the recorder keeps the output (Node::record), every sample written also goes into its
// batch.
template <class T>
class Output {
 public:
  Output(std::unique_ptr<dds::Writer<T>> w, std::string topic, std::size_t peers)
      : w_(std::move(w)), topic_(std::move(topic)), peers_(peers) {}
  void write(const T& sample) {
    w_->write(sample);
    if constexpr (Recorded<T>::available)
      if (record_) record_->add(sample);
  }
  void set_record(RecordOut<T>* r) { record_ = r; }
  dds::Writer<T>& writer() { return *w_; }
  const std::string& topic() const { return topic_; }
  std::size_t peers() const { return peers_; }

 private:
  std::unique_ptr<dds::Writer<T>> w_;
  std::string topic_;
  std::size_t peers_;
  RecordOut<T>* record_ = nullptr;
};

// What compute(k) tells the runtime.
enum class Step {
  Next,    // step k done: go on with k + 1
  Fail,    // the node failed at fail_step() (fail_cause()): report Failed, wait for finish
  Retire,  // swapped out: report Done at fail_step() (retire_reason()), end now
};

class Runner;

// What a node is made with: the run it belongs to and its participant.
struct NodeContext {
  explicit NodeContext(const ProcessOptions& o) : options(o), participant(o) {}
  NodeContext(const ProcessOptions& o, std::unique_ptr<dds::Participant> p)
      : options(o), participant(o, std::move(p)) {}
  ProcessOptions options;
  Participant participant;
};

class Node {
 public:
  virtual ~Node() = default;
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // After every port matched, before Ready: durable inputs that the node needs before it can
  // step (the controller's design model). Default: nothing.
  virtual void prepare() {}
  // The steps the node computes, in order. Defaults: 0 .. scenario steps - 1.
  virtual long long first_step() const { return 0; }
  virtual long long last_step() const;
  // The step to try now, the runtime being at k (default k): a node may skip ahead (a shadow
  // controller that fell behind, one that joined late), never back.
  virtual long long adjust_step(long long k) { return k; }
  // The grant step k needs (default k).
  virtual long long grant_needed(long long k) const { return k; }
  // Whether every input of step k is in (default: every required input port has step k).
  virtual bool ready_for(long long k);
  // A new grant was read (the swap list may have changed). Default: nothing.
  virtual void on_grant() {}
  virtual Step compute(long long k) = 0;
  // The input that step k waits for, to block on (default: the first required port without
  // step k); nullptr when none (then only grants are read).
  virtual InputPort* blocking_input(long long k);
  // A line naming what step k waits for, for the Waiting report (default: empty).
  virtual std::string waiting_detail(long long) const { return ""; }
  // Input samples rejected so far (default: the sum over the input ports).
  virtual long long rejected() const;
  // Of those, the ones refused as not the member's, by the participant that wrote them (the
  // sum over the input ports).
  std::map<dds::Source, long long> rejected_by() const;
  // The law's or node's name reported with Ready (default: empty).
  virtual std::string ready_text() const { return ""; }

  long long fail_step() const { return fail_step_; }
  const std::string& fail_cause() const { return fail_cause_; }
  const std::string& retire_reason() const { return retire_reason_; }
  const ProcessOptions& options() const { return ctx_.options; }
  Participant& participant() { return ctx_.participant; }
  const Participant& participant() const { return ctx_.participant; }
  const std::string& run_id() const { return ctx_.options.run_id; }
  bool has_inputs() const { return !inputs_.empty(); }
  const std::vector<InputPort*>& inputs() const { return inputs_; }

 protected:
  explicit Node(NodeContext& ctx) : ctx_(ctx) {}

  // The port block. `peers`: how many writers (inputs) or readers (outputs) must match before
  // the node is ready. `durable`: TRANSIENT_LOCAL (a late joiner gets the last sample).
  // `required`: the default ready_for(k) waits for this input's step k.
  template <class T>
  Inbox<T>* input(const std::string& topic, std::size_t peers, bool durable,
                  typename Inbox<T>::Validate validate, long long last = kLastOfRun,
                  bool required = true) {
    auto in = std::make_unique<Inbox<T>>(
        participant().dds().template make_reader<T>(topic, {durable}), run_id(),
        last == kLastOfRun ? options().steps - 1 : last, std::move(validate), &participant(),
        participant().writer_of(topic));
    Inbox<T>* p = in.get();
    add_input(std::move(in), topic, peers, required);
    return p;
  }
  // A plain reader that only has to match its writers before the node is ready (a durable
  // input taken in prepare(), such as the design model).
  template <class T>
  dds::Reader<T>* reader(const std::string& topic, std::size_t peers, bool durable) {
    auto r = std::make_unique<ReaderPort<T>>(
        participant().dds().template make_reader<T>(topic, {durable}), topic, peers);
    dds::Reader<T>* p = r->reader.get();
    matchers_.push_back(std::move(r));
    return p;
  }
  // An input port of the node's own kind (e.g. one that keeps samples by instance and step).
  template <class P>
  P* input_port(std::unique_ptr<P> port, const std::string& topic, std::size_t peers,
                bool required = true) {
    P* p = port.get();
    add_input(std::move(port), topic, peers, required);
    return p;
  }
  template <class T>
  Output<T>* output(const std::string& topic, std::size_t peers, bool durable = false) {
    const dds::EndpointQos qos{durable, history_depth(options().grant_window), options().lease};
    auto out = std::make_unique<Output<T>>(participant().dds().template make_writer<T>(topic, qos),
                                           topic, peers);
    Output<T>* p = out.get();
    matchers_.push_back(std::make_unique<Port<Output<T>>>(out.get()));
    outputs_.push_back(std::shared_ptr<void>(std::move(out)));
    return p;
  }
  // The recorder keeps `out`: its samples also go to the recorder in batches of consecutive
  // steps on `record_topic` (record_batch.hpp), whose reader (the orchestrator's) must match
  // before the node is ready. The runtime writes a batch when it is full and whenever the
  // node would wait or ends.
  template <class T>
  void record(Output<T>* out, const std::string& record_topic) {
    const dds::EndpointQos qos{false, record_history_depth(options().grant_window),
                               options().lease};
    auto r = std::make_shared<RecordOut<T>>(
        participant().dds().template make_writer<dds::RecordBatchSample>(record_topic, qos),
        record_topic, run_id(), record_batch_steps(options()));
    out->set_record(r.get());
    matchers_.push_back(std::make_unique<Port<AnyRecordOut>>(r.get()));
    records_.push_back(std::move(r));
  }
  // The last step an input sample may carry: the run's last step (scenario steps - 1).
  static constexpr long long kLastOfRun = -2;
  // The run's step count from the scenario when the command line did not give one (--steps):
  // call before declaring ports.
  void set_run_steps(long long steps) {
    if (ctx_.options.steps < 0) ctx_.options.steps = steps;
  }
  // For compute(): report a failure at `step`, or a retirement.
  Step fail(long long step, std::string cause) {
    fail_step_ = step;
    fail_cause_ = std::move(cause);
    return Step::Fail;
  }
  Step retire(long long last_done, std::string reason) {
    fail_step_ = last_done;
    retire_reason_ = std::move(reason);
    return Step::Retire;
  }

 private:
  friend class Runner;
  struct AnyPort {
    virtual ~AnyPort() = default;
    // The plain count reached (when the transport cannot list its matches).
    virtual bool matched(std::chrono::nanoseconds timeout) = 0;
    // How many of the matched endpoints are the run's members' (Participant::count_members).
    virtual std::optional<std::size_t> members(const Participant& ls) = 0;
    virtual std::size_t peers() const = 0;
    virtual std::string name() const = 0;
  };
  // A writer's port: an Output<T>, or a recorded output's batch writer (AnyRecordOut).
  template <class W>
  struct Port : AnyPort {
    explicit Port(W* o) : out(o) {}
    bool matched(std::chrono::nanoseconds t) override {
      return out->writer().wait_for_readers(out->peers(), t);
    }
    // Readers of any member, and the orchestrator's (the recorder).
    std::optional<std::size_t> members(const Participant& ls) override {
      return ls.count_members(out->writer().matched_sources(), "", true);
    }
    std::size_t peers() const override { return out->peers(); }
    std::string name() const override { return out->topic(); }
    W* out;
  };
  template <class T>
  struct ReaderPort : AnyPort {
    ReaderPort(std::unique_ptr<dds::Reader<T>> r, std::string t, std::size_t n)
        : reader(std::move(r)), topic(std::move(t)), n_peers(n) {}
    bool matched(std::chrono::nanoseconds t) override {
      return reader->wait_for_writers(n_peers, t);
    }
    // Writers of the member meant to write the topic.
    std::optional<std::size_t> members(const Participant& ls) override {
      return ls.count_members(reader->matched_sources(), ls.writer_of(topic), false);
    }
    std::size_t peers() const override { return n_peers; }
    std::string name() const override { return topic; }
    std::unique_ptr<dds::Reader<T>> reader;
    std::string topic;
    std::size_t n_peers;
  };
  struct InputEntry {
    std::unique_ptr<InputPort> port;
    std::string topic;
    std::size_t peers;
    bool required;
  };
  void add_input(std::unique_ptr<InputPort> port, const std::string& topic, std::size_t peers,
                 bool required);

  // Writes every recorded output's batch that holds samples.
  void flush_records() {
    for (auto& r : records_) r->flush();
  }

  NodeContext& ctx_;
  std::vector<std::shared_ptr<void>> outputs_;          // the Output<T>s
  std::vector<std::shared_ptr<AnyRecordOut>> records_;  // their batches (record())
  std::vector<std::unique_ptr<AnyPort>> matchers_;      // outputs and plain readers, in order
  std::vector<InputEntry> input_entries_;
  std::vector<InputPort*> inputs_, required_;
  long long fail_step_ = -1;
  std::string fail_cause_, retire_reason_;
};

// Drives one node through its lifecycle. pump() does what can be done now, waiting at most
// `timeout` for input; run() is the blocking loop of a node in its own process (Waiting
// reports after kWaitReport, give-up after give_up_s without any input).
class Runner {
 public:
  enum class Phase { Starting, Stepping, Done, Finished };
  explicit Runner(Node& node) : node_(node) {}
  // Waits (up to `timeout`) for every port to match, runs prepare(), writes Ready. Throws
  // std::runtime_error naming the first port that did not match.
  void start(std::chrono::nanoseconds timeout);
  // Computes every step that is granted and ready; when none is, takes input (or grants),
  // waiting up to `timeout`, and tries once more. Returns whether anything came in or was
  // computed.
  bool pump(std::chrono::nanoseconds timeout);
  // start() and pump() until the run is finished; the exit code of the process. When either
  // throws, the node says Failed with the exception's text (while its writers are there: the
  // orchestrator tells a process that is ending from one that lost its lease) and rethrows.
  int run();
  Phase phase() const { return phase_; }
  long long step() const { return k_; }
  Node& node() { return node_; }

 private:
  bool compute_ready();
  int run_until_finished();
  // Takes from every input but `waited` (at most every few ms), so that none fills up.
  void drain_inputs(InputPort* waited);
  // Waits for the finish grant (bounded by give_up_s), the inputs taken from meanwhile.
  void await_finish();
  void done(long long step, const std::string& text = "");
  Node& node_;
  Phase phase_ = Phase::Starting;
  long long k_ = 0;
  std::chrono::steady_clock::time_point next_drain_{};
};

// Match timeout of a node's ports: shorter than the orchestrator's startup timeout (30 s), so
// the node names the port that did not match before the orchestrator gives up on it.
inline constexpr std::chrono::seconds kMatchTimeout{20};

// The main of a node's process: parses the options (parse_process_options), applies the DDS
// configuration, makes the node with the application's wiring (which member writes each
// topic: ProcessOptions::writers) and runs it. 0 after a finished run, 1 on an error (printed
// on stderr), 2 on a bad option.
int node_main(const std::string& component, int argc, char** argv, const TopicWriters& writers,
              const std::function<std::unique_ptr<Node>(NodeContext&)>& make);
template <class N>
std::unique_ptr<Node> make_node(NodeContext& c) {
  return std::make_unique<N>(c);
}
template <class N>
int node_main(const std::string& component, int argc, char** argv, const TopicWriters& writers) {
  return node_main(component, argc, argv, writers,
                   std::function<std::unique_ptr<Node>(NodeContext&)>(&make_node<N>));
}

}  // namespace scole::lockstep
