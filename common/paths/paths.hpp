// Where a scole program finds its data: scenarios/, models/, config/ and idl/ under one data
// directory. $SCOLE_DATA_DIR when set; else <directory of the executable>/../share/scole, the
// layout of an installed tree (bin/, share/scole/) and of the build tree (build/bin/, and
// build/share/scole/ linking to the source tree); last, the install prefix's share/scole (for a
// program built outside the tree against an installed one). An installed program needs no
// source tree.
#pragma once

#include <string>

namespace scole {

// The directory of the running executable (/proc/self/exe); throws std::runtime_error if it
// cannot be read.
std::string exe_dir();
// The data directory (see above). Throws std::runtime_error naming the directories it tried
// when none exists.
std::string data_dir();
// Where running orchestrators register (<dir>/<run_id>.json: domain, vendor, profile, scenario,
// steps, pid): $SCOLE_RUN_REGISTRY, else /tmp/scole-runs.
std::string run_registry_dir();

}  // namespace scole
