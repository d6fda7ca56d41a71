// A kind of component that is not the project's: the toy reads the plant's state every step
// and writes its rigid-body roll angle on a topic of its own that no member reads. It exists
// to show that a kind is one row of the table (nodes/components.hpp) and a node class: the
// conductors, in process and over DDS, run it with the others without a line of theirs
// naming it.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "common/lockstep/node.hpp"
#include "idl/samples.hpp"
#include "nodes/topics.hpp"

namespace toy {

inline constexpr const char* kTopicToy = "toy/roll";

// What the toy saw, in process: the steps it computed and the last state's first DOF.
struct Seen {
  long long steps = 0;
  long long last_step = -1;
  bool in_order = true;
};
inline Seen& seen() {
  static Seen s;
  return s;
}

class ToyNode : public scole::lockstep::Node {
 public:
  explicit ToyNode(scole::lockstep::NodeContext& c) : Node(c) {
    state_ = input<scole::dds::PlantStateSample>(
        scole::kTopicPlantState, 1, false,
        [](const scole::dds::PlantStateSample& x) {
          return x.x.empty() ? std::string("no DOF") : std::string();
        },
        options().steps);
    out_ = output<scole::dds::MeasurementSample>(kTopicToy, 0);
    m_.run_id = run_id();
    if (const char* f = std::getenv("SCOLE_TOY_OUT")) file_ = std::fopen(f, "w");
    if (const char* f = std::getenv("SCOLE_TOY_FAIL_AT")) fail_at_ = std::atoll(f);
  }
  ~ToyNode() override {
    if (file_) std::fclose(file_);
  }
  scole::lockstep::Step compute(long long k) override {
    if (k == fail_at_) return fail(k, "the toy fails here on purpose");
    const auto& s = state_->pop(k);
    m_.step = k;
    m_.values.assign(1, s.x[3]);  // the first node's roll (rad)
    out_->write(m_);
    Seen& v = seen();
    v.in_order = v.in_order && k == v.last_step + 1;
    v.last_step = k;
    ++v.steps;
    if (file_) std::fprintf(file_, "%lld %.17g\n", k, s.x[3]);
    return scole::lockstep::Step::Next;
  }

 private:
  scole::lockstep::Inbox<scole::dds::PlantStateSample>* state_;
  scole::lockstep::Output<scole::dds::MeasurementSample>* out_;
  scole::dds::MeasurementSample m_;
  std::FILE* file_ = nullptr;
  long long fail_at_ = -1;  // SCOLE_TOY_FAIL_AT: the step the toy fails at (none: -1)
};

}  // namespace toy
