// DDS Security of a distributed run (`scole run --secure`, scenario key `scenario.secure`): a
// CA of the run's own, an identity per member and for the orchestrator, a governance document
// for the run's domain and a permissions document per participant, written with OpenSSL's
// library (libcrypto) into the run's `secure/` folder, every file mode 0600:
//
//   secure/ca/identity_ca.pem, ca_key.pem      the run's CA (it also signs the documents)
//   secure/<participant>/                       one folder per participant (dds::Security):
//     identity_ca.pem permissions_ca.pem        the CA's certificate (public)
//     identity.pem identity_fastdds.pem         its certificates for Cyclone and for Fast DDS,
//                                               OU=cyclone[-k],CN=<participant> and
//                                               OU=fastdds[-k],CN=<participant>
//     identity_key.pem                          their key, ECDSA P-256 (prime256v1)
//     governance.p7s                            the domain's rules, S/MIME signed by the CA
//     permissions.p7s                           what it may publish and subscribe to (a grant
//                                               for each certificate)
//
// Two certificates because the two vendors' participants of a run must meet in one order: k is
// chosen so that every Cyclone participant has a lower GUID than every Fast DDS one (the GUID
// prefix is a hash of the certificate's subject), so that the Cyclone side begins each
// handshake between them; Fast DDS 2.9's beginning (DH+MODP-2048-256) fails in Cyclone 0.10
// (secure.cpp, vendor_subject; docs/security.md).
// A participant's folder is all it needs (a component on another host gets only its own).
// The governance refuses unauthenticated participants and protects discovery, liveliness and
// every topic with signatures (Mode::Sign: RTPS messages and submessages signed, AES-GMAC; the
// payloads through the submessages that carry them; a mixed run's submessages only) or
// encryption (Mode::Encrypt: AES-GCM). The permissions of a member are the topics its node's
// ports declare (run/ports.hpp); the orchestrator publishes the grants and swap replies and
// reads every scole topic; `scole swap` writes swap requests and reads the replies. Everything
// is allowed on the run's domain only, until the certificates expire (a year), and denied
// otherwise.
#pragma once

#include <map>
#include <set>
#include <string>

#include "common/dds/transport.hpp"

namespace scole::secure {

enum class Mode { None, Sign, Encrypt };
// "none", "sign" or "encrypt"; throws std::invalid_argument "<what> = <value>: expected ...".
Mode mode_from_string(const std::string& value, const std::string& what);
const char* to_string(Mode m);

// The topics a participant may write and read (fnmatch patterns allowed: "scole/*").
struct Access {
  std::set<std::string> publish, subscribe;
};

// The orchestrator's own and `scole swap`'s.
Access orchestrator_access(const std::map<std::string, Access>& members);
Access swap_access();
inline constexpr const char* kOrchestrator = "orchestrator";
inline constexpr const char* kSwap = "swap";

// Writes `dir` (made with mode 0700; a folder already there is replaced): the CA, and for each
// participant of `access` its folder. `mixed`: the run has participants of both vendors
// (--dds mixed); its governance protects every submessage but not whole RTPS messages, which
// Cyclone 0.10 and Fast DDS 2.9 cannot begin with reliably (secure.cpp, governance). Throws
// std::runtime_error naming the file or the OpenSSL call that failed.
void write_run_security(const std::string& dir, Mode mode, int domain, const std::string& run_id,
                        const std::map<std::string, Access>& access, bool mixed = false);

// The files of one participant's folder.
inline dds::Security security_of(const std::string& dir, const std::string& participant) {
  return dds::Security::in_dir(dir + "/" + participant);
}

}  // namespace scole::secure
