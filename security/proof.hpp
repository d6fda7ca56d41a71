// Proofs made with a run's secret: an HMAC-SHA256 over a sample's fields, so that a sample
// that says it comes from the owner of the secret can be checked by whoever holds it, and a
// participant that only sees the bus proves nothing. Used without DDS Security as with it:
// a swap request proves it comes from the user who started the run (the key is in the run's
// registry entry, readable by that user only), a swap reply that it comes from the run's
// orchestrator.
#pragma once

#include <initializer_list>
#include <string>

namespace scole::secure {

// A new secret: 32 bytes from the kernel's random source, as 64 lowercase hex digits.
// Throws std::runtime_error if the source fails.
std::string new_key();

// The proof of `fields` under `key` (hex digits): HMAC-SHA256 over the fields, each
// preceded by its length (so that no two lists of fields give the same bytes), as 64 hex
// digits. Throws std::invalid_argument on a key that is not 64 hex digits.
std::string proof(const std::string& key, std::initializer_list<std::string> fields);

// Whether `given` is the proof `want` (compared in constant time; false on another length).
bool same_proof(const std::string& want, const std::string& given);

}  // namespace scole::secure
