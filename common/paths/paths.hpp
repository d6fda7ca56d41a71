// Where a scole program finds its data: scenarios/, models/, config/ and idl/ under one data
// directory. $SCOLE_DATA_DIR when set; else <directory of the executable>/../share/scole, the
// layout of an installed tree (bin/, share/scole/) and of the build tree (build/bin/, and
// build/share/scole/ linking to the source tree); last, the install prefix's share/scole (for a
// program built outside the tree against an installed one). An installed program needs no
// source tree.
//
// And where the runs of this user meet: the run registry, a private directory of the user
// (docs/security.md, "The run's files"), handled as a daemon handles its own: checked before
// anything in it is read or written, every file of it opened without following a link.
#pragma once

#include <optional>
#include <string>

namespace scole {

// The directory of the running executable (/proc/self/exe); throws std::runtime_error if it
// cannot be read.
std::string exe_dir();
// The data directory (see above). Throws std::runtime_error naming the directories it tried
// when none exists.
std::string data_dir();

// Where running orchestrators register (<dir>/<run_id>.json: domain, vendor, profile, scenario,
// steps, pid) and lock their DDS domains (<dir>/domain-<d>.lock): $SCOLE_RUN_REGISTRY; else
// $XDG_RUNTIME_DIR/scole when $XDG_RUNTIME_DIR is a directory of the user's that no one else
// may write; else /run/scole for root; else /tmp/scole-<uid>. The path alone: private_run_dir()
// checks it.
std::string run_registry_dir();
// run_registry_dir(), checked: a directory (not a symlink) owned by the effective user, neither
// group- nor world-writable, and not reached through a symlink owned by a user other than the
// effective one or root. Made 0700 (any missing parent too) when absent and `create`; when
// absent and not `create`, returned as it is (there is nothing in it to read). Throws
// std::invalid_argument naming the path and what is wrong with it.
std::string private_run_dir(bool create);
// The first symlink on `path` (the path itself or a folder on its way, each link followed as
// the kernel would, relative ones from where they are) owned by a user other than the
// effective one or root, said as "<link> is a symlink owned by uid N"; empty when there is
// none. What does not exist yet ends the walk (it will be made by us).
std::string foreign_symlink_on(const std::string& path);
// `run_id` checked as a file name of the registry (1..200 letters, digits, '-', '_', '.', as
// `scole run --run-id` takes; not "." or ".."); throws std::invalid_argument naming `what`
// otherwise.
const std::string& checked_run_id(const std::string& run_id, const std::string& what);
// A file of the private run directory, read as its owner trusts it: opened O_NOFOLLOW, a
// regular file owned by the effective user, neither group- nor world-writable, at most 1 MiB.
// nullopt when it does not exist; throws std::invalid_argument naming the file and what is
// wrong with it otherwise.
std::optional<std::string> read_private_file(const std::string& path);

}  // namespace scole
