// Proofs made with a run's secret: an HMAC-SHA256 over a sample's fields, so that a sample
// that says it comes from a holder of the secret can be checked by whoever holds it, and a
// participant that only sees the bus proves nothing. Used without DDS Security as with it:
// - a grant proves it comes from the run's orchestrator, and a member's Status that it comes
//   from the process started for that member, on the participant that wrote it (the run key:
//   a 0600 file in the orchestrator's private registry, common/lockstep);
// - a swap request proves it comes from the user who started the run, a swap reply that it
//   comes from the run's orchestrator (the swap key, in the run's registry entry; run/).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace scole::proof {

// A new secret: 32 bytes from the kernel's random source, as 64 lowercase hex digits.
// Throws std::runtime_error if the source fails.
std::string new_key();

// Whether `key` is a key as new_key() makes them (64 lowercase hex digits).
bool is_key(const std::string& key);

// The fields of a proof, in order. Each is taken with its length before it (8 bytes, little
// endian), so that no two lists of fields give the same bytes; a list of strings or of
// integers is its count, then its items.
class Fields {
 public:
  Fields& add(const std::string& s);
  Fields& add(std::int64_t x) { return add(std::to_string(x)); }
  Fields& add(const std::vector<std::string>& v);
  Fields& add(const std::vector<std::int64_t>& v);
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// The proof of `fields` under `key`: HMAC-SHA256, as 64 hex digits. Throws
// std::invalid_argument on a key that is not 64 hex digits.
std::string make(const std::string& key, const Fields& fields);
std::string make(const std::string& key, std::initializer_list<std::string> fields);

// Whether `given` is the proof `want` (compared in constant time; false on another length).
bool same(const std::string& want, const std::string& given);

}  // namespace scole::proof
