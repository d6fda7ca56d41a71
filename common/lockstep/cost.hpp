// The per-step cost of a process, for `scole bench`: CPU time, context switches (voluntary and
// involuntary) and DDS samples written and taken over the steps it computed, from getrusage
// (RUSAGE_SELF: every thread, DDS's own included) and dds::io_counts(). begin() marks the
// start of stepping, end() its end (the first call counts); write() puts the difference in
// $SCOLE_COST_DIR/<name>-<pid>.json when that variable is set, and does nothing otherwise.
// With it set and SCOLE_COST_SPLIT=1 as well, the split of the CPU time too (it costs a few
// thread-CPU clock reads a step and sample: about 3 % of the CPU, 5 % of the speed): the thread
// that called begin() (the node's or the orchestrator's main thread) against the process's other
// threads (DDS's receive and event threads, the recorder's writers), and of the main thread's, the
// time inside Node::compute (Compute spans) and inside DDS writes and takes (dds::IoCounts).
#pragma once

#include <string>

namespace scole::lockstep::cost {

void begin();
void end();
// The calling thread's CPU time from construction to end counts as compute (when on).
class Compute {
 public:
  Compute();
  ~Compute();
  Compute(const Compute&) = delete;
  Compute& operator=(const Compute&) = delete;

 private:
  double t0_ = -1, io0_ = 0;
};
// `steps`: the steps computed between begin() and end().
void write(const std::string& name, const std::string& component, long long steps);

}  // namespace scole::lockstep::cost
