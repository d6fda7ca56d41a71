#include "common/proof/proof.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <sys/random.h>

#include <stdexcept>

namespace scole::proof {

namespace {

std::string hex(const unsigned char* p, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s(2 * n, '0');
  for (std::size_t i = 0; i < n; ++i) {
    s[2 * i] = digits[p[i] >> 4];
    s[2 * i + 1] = digits[p[i] & 15];
  }
  return s;
}

int digit(char c) {
  return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
}

bool key_bytes(const std::string& key, std::vector<unsigned char>& out) {
  if (key.size() != 64) return false;
  out.assign(32, 0);
  for (std::size_t i = 0; i < 64; ++i) {
    const int v = digit(key[i]);
    if (v < 0) return false;
    out[i / 2] = static_cast<unsigned char>(out[i / 2] | (i % 2 ? v : v << 4));
  }
  return true;
}

void length(std::string& out, std::uint64_t n) {
  for (int b = 0; b < 8; ++b) out.push_back(static_cast<char>((n >> (8 * b)) & 0xff));
}

}  // namespace

Fields& Fields::add(const std::string& s) {
  length(bytes_, s.size());
  bytes_ += s;
  return *this;
}

Fields& Fields::add(const std::vector<std::string>& v) {
  add(static_cast<std::int64_t>(v.size()));
  for (const auto& s : v) add(s);
  return *this;
}

Fields& Fields::add(const std::vector<std::int64_t>& v) {
  add(static_cast<std::int64_t>(v.size()));
  for (const std::int64_t x : v) add(x);
  return *this;
}

std::string new_key() {
  unsigned char k[32];
  std::size_t got = 0;
  while (got < sizeof k) {
    const ssize_t n = ::getrandom(k + got, sizeof k - got, 0);
    if (n <= 0) throw std::runtime_error("getrandom failed: no secret for the run");
    got += static_cast<std::size_t>(n);
  }
  return hex(k, sizeof k);
}

bool is_key(const std::string& key) {
  std::vector<unsigned char> k;
  return key_bytes(key, k);
}

std::string make(const std::string& key, const Fields& fields) {
  std::vector<unsigned char> k;
  if (!key_bytes(key, k)) throw std::invalid_argument("a run's key is 64 hex digits");
  const std::string& msg = fields.bytes();
  unsigned char out[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (HMAC(EVP_sha256(), k.data(), static_cast<int>(k.size()),
           reinterpret_cast<const unsigned char*>(msg.data()), msg.size(), out, &len) == nullptr)
    throw std::runtime_error("HMAC-SHA256 failed");
  return hex(out, len);
}

std::string make(const std::string& key, std::initializer_list<std::string> fields) {
  Fields f;
  for (const auto& s : fields) f.add(s);
  return make(key, f);
}

bool same(const std::string& want, const std::string& given) {
  return want.size() == given.size() && CRYPTO_memcmp(want.data(), given.data(), want.size()) == 0;
}

}  // namespace scole::proof
