// The per-step cost of a process, for `scole bench`: CPU time, context switches (voluntary and
// involuntary) and DDS samples written and taken over the steps it computed, from getrusage
// (RUSAGE_SELF: every thread, DDS's own included) and dds::io_counts(). begin() marks the
// start of stepping, end() its end (the first call counts); write() puts the difference in
// $SCOLE_COST_DIR/<name>-<pid>.json when that variable is set, and does nothing otherwise.
#pragma once

#include <string>

namespace scole::lockstep::cost {

void begin();
void end();
// `steps`: the steps computed between begin() and end().
void write(const std::string& name, const std::string& component, long long steps);

}  // namespace scole::lockstep::cost
