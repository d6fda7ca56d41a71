// DDS configuration shipped in config/: which XML files a process uses, and applying them.
//
//   config/cyclonedds-<profile>.xml   Cyclone DDS, read through CYCLONEDDS_URI
//   config/fastdds-<profile>.xml      Fast DDS XML profiles (default participant and writer)
//
// Profiles shipped: "loopback" (127.0.0.1 only, no multicast). The *-unicast-peers.xml.in
// files are templates for several hosts; fill them and point SCOLE_CONFIG_DIR at the result.
#pragma once

#include <string>

namespace scole::dds {

// The directory holding the XML files: the environment variable SCOLE_CONFIG_DIR if set and
// non-empty, else the source tree's config/ (compile definition SCOLE_CONFIG_DIR).
std::string config_dir();

struct AppliedConfig {
  std::string cyclone_file;  // absolute path of the Cyclone DDS XML
  std::string fastdds_file;  // absolute path of the Fast DDS XML profiles
};

// Makes every participant this process creates afterwards use `profile`:
// - sets CYCLONEDDS_URI to file://<config_dir>/cyclonedds-<profile>.xml (read by Cyclone when
//   the process's first participant of a domain is created; inherited by child processes);
// - sets FASTRTPS_DEFAULT_PROFILES_FILE to <config_dir>/fastdds-<profile>.xml (for child
//   processes); the first Fast DDS participant of the process loads it into the
//   DomainParticipantFactory (load_fastdds_profiles), which makes its default participant and
//   data-writer profiles the defaults.
// Call it once, early in main and before any participant exists; calling it again with the
// same profile is harmless. Throws std::invalid_argument naming the file if one is missing.
AppliedConfig apply_config(const std::string& profile = "loopback");
// The same from the XML files in `dir` (a run's own configuration, named in its registry entry).
AppliedConfig apply_config(const std::string& profile, const std::string& dir);

// Loads the Fast DDS profiles file of the last apply_config into the DomainParticipantFactory
// (once; nothing before apply_config). make_participant calls it before a Fast DDS participant:
// a process without one never makes the factory, whose static teardown sleeps 100 ms at exit
// (Fast DDS 2.9 RTPSDomain::stopAll). Throws std::runtime_error if Fast DDS rejects the file.
void load_fastdds_profiles();

}  // namespace scole::dds
