// Internal: the member-level conversions the generated Cyclone traits
// (idl/cyclone_traits.hpp, from idl/gen_samples.py) are written in. Writing lends the
// sample's storage to the C struct idlc generates (dds_write serializes before returning);
// reading copies the C struct into owned storage.
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "idl/cyclone/scole.h"

namespace scole::dds::cyclone {

inline char* lend(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <class Seq, class E>
void lend_buffer(Seq& q, const std::vector<E>& v) {
  q._maximum = q._length = static_cast<uint32_t>(v.size());
  q._buffer = const_cast<std::remove_pointer_t<decltype(q._buffer)>*>(
      reinterpret_cast<const std::remove_pointer_t<decltype(q._buffer)>*>(v.data()));
  q._release = false;
}
inline void lend(dds_sequence_double& q, const std::vector<double>& v) { lend_buffer(q, v); }
inline void lend(dds_sequence_long& q, const std::vector<std::int32_t>& v) { lend_buffer(q, v); }
inline void lend(dds_sequence_long_long& q, const std::vector<std::int64_t>& v) {
  lend_buffer(q, v);
}
// `ptrs` holds the char* array for the lifetime of the write.
inline void lend(dds_sequence_string& q, const std::vector<std::string>& v,
                 std::vector<char*>& ptrs) {
  ptrs.clear();
  for (const auto& s : v) ptrs.push_back(lend(s));
  q._maximum = q._length = static_cast<uint32_t>(v.size());
  q._buffer = ptrs.data();
  q._release = false;
}

inline void copy(const char* s, std::string& out) {
  if (s != nullptr) {
    out.assign(s);
  } else {
    out.clear();
  }
}
template <class Seq, class E>
void copy_buffer(const Seq& q, std::vector<E>& out) {
  out.assign(q._buffer, q._buffer + q._length);
}
inline void copy(const dds_sequence_double& q, std::vector<double>& out) { copy_buffer(q, out); }
inline void copy(const dds_sequence_long& q, std::vector<std::int32_t>& out) {
  copy_buffer(q, out);
}
inline void copy(const dds_sequence_long_long& q, std::vector<std::int64_t>& out) {
  copy_buffer(q, out);
}
inline void copy(const dds_sequence_string& q, std::vector<std::string>& out) {
  out.resize(q._length);
  for (uint32_t i = 0; i < q._length; ++i) copy(q._buffer[i], out[i]);
}

}  // namespace scole::dds::cyclone
