#include "security/secure.hpp"

#include <fcntl.h>
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include "common/lockstep/lockstep.hpp"
#include "nodes/topics.hpp"

namespace scole::secure {

namespace {

// How long the certificates and permissions hold (from an hour before the run).
constexpr long kValidity_s = 365L * 24 * 3600;

[[noreturn]] void fail(const std::string& what) {
  const unsigned long e = ERR_get_error();
  char buf[256] = "no OpenSSL error";
  if (e != 0) ERR_error_string_n(e, buf, sizeof buf);
  throw std::runtime_error("DDS Security: " + what + ": " + buf);
}

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
void free_bio(BIO* b) { BIO_free(b); }
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Bio = std::unique_ptr<BIO, Deleter<BIO, free_bio>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

Key new_key() {
  Key k(EVP_EC_gen("prime256v1"));
  if (!k) fail("EVP_EC_gen(prime256v1)");
  return k;
}

void add_extension(X509* x, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, x, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) fail(std::string("X509V3_EXT_conf_nid(") + value + ")");
  const int ok = X509_add_ext(x, ext, -1);
  X509_EXTENSION_free(ext);
  if (ok != 1) fail("X509_add_ext");
}

// A subject of one or more entries ({"OU", "fastdds"}, {"CN", "plant"}), in that order.
using Subject = std::vector<std::pair<std::string, std::string>>;

void set_subject(X509_NAME* name, const Subject& subject) {
  for (const auto& [field, value] : subject)
    if (X509_NAME_add_entry_by_txt(name, field.c_str(), MBSTRING_ASC,
                                   reinterpret_cast<const unsigned char*>(value.c_str()), -1, -1,
                                   0) != 1)
      fail("the certificate subject " + field + "=" + value + " (at most 64 characters)");
}

// A certificate of `subject` for `key`, signed by `signer` (the issuer's key; `issuer` null:
// self signed, a CA).
Cert make_cert(const Subject& subject, EVP_PKEY* key, X509* issuer, EVP_PKEY* signer, long serial) {
  Cert x(X509_new());
  if (!x) fail("X509_new");
  X509_set_version(x.get(), 2);
  ASN1_INTEGER_set(X509_get_serialNumber(x.get()), serial);
  X509_gmtime_adj(X509_getm_notBefore(x.get()), -3600);
  X509_gmtime_adj(X509_getm_notAfter(x.get()), kValidity_s);
  if (X509_set_pubkey(x.get(), key) != 1) fail("X509_set_pubkey");
  set_subject(X509_get_subject_name(x.get()), subject);
  X509* const ca = issuer ? issuer : x.get();
  if (X509_set_issuer_name(x.get(), X509_get_subject_name(ca)) != 1) fail("X509_set_issuer_name");
  if (issuer == nullptr) {
    add_extension(x.get(), ca, NID_basic_constraints, "critical,CA:TRUE");
    add_extension(x.get(), ca, NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    add_extension(x.get(), ca, NID_basic_constraints, "CA:FALSE");
    add_extension(x.get(), ca, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  if (X509_sign(x.get(), signer, EVP_sha256()) == 0)
    fail("X509_sign(" + subject.back().second + ")");
  return x;
}

// The first bit of SHA-256 over the DER encoding of `subject`. DDS Security 1.1 (9.3.3) makes a
// participant's GUID prefix 1 followed by the first 47 bits of that hash, so this bit decides
// which of two participants has the lower GUID.
bool subject_hash_high(const Subject& subject) {
  std::unique_ptr<X509_NAME, Deleter<X509_NAME, X509_NAME_free>> name(X509_NAME_new());
  if (!name) fail("X509_NAME_new");
  set_subject(name.get(), subject);
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  if (X509_NAME_digest(name.get(), EVP_sha256(), md, &n) != 1 || n == 0) fail("X509_NAME_digest");
  return (md[0] & 0x80) != 0;
}

// The subject of participant `name`'s certificate for one vendor: OU=<vendor>[-<k>], CN=<name>,
// k the first number (none, 1, 2, ...) that gives a Cyclone subject a hash starting with 0 and
// a Fast DDS subject one starting with 1. So every Cyclone participant of a run has a lower GUID
// than every Fast DDS one, and both vendors (DDS Security 9.3.2.5.2: the lower GUID begins) let
// the Cyclone participant begin the handshake. The other way round fails with the packaged
// versions: Fast DDS 2.9 offers only DH+MODP-2048-256 and writes its public key as the bare
// number, which Cyclone 0.10 reads as an ASN.1 INTEGER ("Failed to convert octet sequence to
// ASN1 integer"); Cyclone begins with ECDH+prime256v1-CEUM, which Fast DDS 2.9 takes.
Subject vendor_subject(const std::string& name, dds::Vendor vendor) {
  const bool want_high = vendor == dds::Vendor::FastDds;
  const std::string tag(dds::to_string(vendor));
  for (int k = 0; k < 4096; ++k) {
    const Subject s{{"OU", k == 0 ? tag : tag + "-" + std::to_string(k)}, {"CN", name}};
    if (subject_hash_high(s) == want_high) return s;
  }
  fail("no subject for " + name + " (" + tag + ")");  // 2^-4096: never
}

// `x`'s subject as RFC 2253 writes it ("CN=plant,OU=cyclone": the last entry first), the form
// Fast DDS 2.9 compares a grant's subject_name with, entry by entry (Cyclone accepts any order).
std::string rfc2253_subject(X509* x) {
  Bio b(BIO_new(BIO_s_mem()));
  if (!b || X509_NAME_print_ex(b.get(), X509_get_subject_name(x), 0,
                               XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB) < 0)
    fail("X509_NAME_print_ex");
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return std::string(data, static_cast<size_t>(n));
}

std::string pem_of(X509* x) {
  Bio b(BIO_new(BIO_s_mem()));
  if (!b || PEM_write_bio_X509(b.get(), x) != 1) fail("PEM_write_bio_X509");
  return bio_text(b.get());
}

std::string pem_of(EVP_PKEY* k) {
  Bio b(BIO_new(BIO_s_mem()));
  if (!b || PEM_write_bio_PrivateKey(b.get(), k, nullptr, nullptr, 0, nullptr, nullptr) != 1)
    fail("PEM_write_bio_PrivateKey");
  return bio_text(b.get());
}

// `doc` S/MIME signed by the CA: multipart/signed, the signature detached, the document as
// text/plain (what both vendors' Access-Permissions plugins read).
std::string smime_signed(const std::string& doc, X509* ca, EVP_PKEY* ca_key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT;
  Bio in(BIO_new_mem_buf(doc.data(), static_cast<int>(doc.size())));
  if (!in) fail("BIO_new_mem_buf");
  Pkcs7 p7(PKCS7_sign(ca, ca_key, nullptr, in.get(), flags));
  if (!p7) fail("PKCS7_sign");
  Bio content(BIO_new_mem_buf(doc.data(), static_cast<int>(doc.size())));
  Bio out(BIO_new(BIO_s_mem()));
  if (!content || !out || SMIME_write_PKCS7(out.get(), p7.get(), content.get(), flags) != 1)
    fail("SMIME_write_PKCS7");
  return bio_text(out.get());
}

// Writes `text` to a new file `path` of mode 0600.
void write_private(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) throw std::runtime_error(path + ": " + std::strerror(errno));
  ::fchmod(fd, 0600);  // an existing file keeps its mode otherwise
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      throw std::runtime_error(path + ": " + std::strerror(err));
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) throw std::runtime_error(path + ": " + std::strerror(errno));
}

void make_private_dir(const std::string& dir) {
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
    throw std::runtime_error(dir + ": " + std::strerror(errno));
  ::chmod(dir.c_str(), 0700);
}

// "2026-12-15T13:00:00" (UTC), `offset_s` from now.
std::string utc(long offset_s) {
  const std::time_t t = std::time(nullptr) + offset_s;
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

const char* kind_of(Mode m) { return m == Mode::Encrypt ? "ENCRYPT" : "SIGN"; }

// clang-format off (the documents line by line)
// OMG DDS Security 1.1, 9.4.1.2 (the elements in the schema's order, which both vendors need).
// Signed: the payload is not signed on its own (data_protection_kind NONE): Fast DDS 2.9 fails
// to decode every payload so signed ("Error decoding encoded payload", the run stalls at step
// 0), and the submessage's signature (metadata_protection_kind SIGN) covers the payload it
// carries anyway, as the message's (rtps_protection_kind) covers the submessages.
// Both vendors (`mixed`): whole messages are not protected (rtps_protection_kind NONE), every
// submessage still is. With it, a Cyclone 0.10 participant that began the handshake stops
// waiting for the remote's crypto tokens (it takes them as there at once) and forgets the
// handshake 100 ms after its final message; Fast DDS 2.9 often drops that first final message
// and sends its reply again a second later, which Cyclone then ignores ("handshake not found"):
// the pair never matches. Without it, Cyclone waits for Fast DDS's tokens and sends the final
// message again when the reply comes again (docs/security.md).
std::string governance(Mode m, int domain, bool mixed) {
  const std::string k = kind_of(m), d = std::to_string(domain);
  const std::string data = m == Mode::Encrypt ? "ENCRYPT" : "NONE";
  const std::string rtps = mixed ? "NONE" : k;
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n"
         "      <domains><id>" +
         d +
         "</id></domains>\n"
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>" +
         k +
         "</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>" +
         k +
         "</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>" +
         rtps +
         "</rtps_protection_kind>\n"
         "      <topic_access_rules>\n"
         "        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>" +
         k +
         "</metadata_protection_kind>\n"
         "          <data_protection_kind>" +
         data +
         "</data_protection_kind>\n"
         "        </topic_rule>\n"
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

std::string topics_xml(const char* what, const std::set<std::string>& topics) {
  if (topics.empty()) return "";
  std::string s = std::string("        <") + what + "><topics>\n";
  for (const auto& t : topics) s += "          <topic>" + t + "</topic>\n";
  return s + "        </topics></" + what + ">\n";
}

// OMG DDS Security 1.1, 9.4.1.3: a grant for each of `subjects` (the certificates of one
// participant, RFC 2253), the same rules, allowed on `domain` only.
std::string permissions(const std::string& name, const std::vector<std::string>& subjects,
                        const Access& a, int domain) {
  std::string grants;
  for (std::size_t i = 0; i < subjects.size(); ++i)
    grants += "    <grant name=\"" + name + "." + std::to_string(i) +
              "\">\n"
              "      <subject_name>" +
              subjects[i] +
              "</subject_name>\n"
              "      <validity><not_before>" +
              utc(-3600) + "</not_before><not_after>" + utc(kValidity_s) +
              "</not_after></validity>\n"
              "      <allow_rule>\n"
              "        <domains><id>" +
              std::to_string(domain) + "</id></domains>\n" + topics_xml("publish", a.publish) +
              topics_xml("subscribe", a.subscribe) +
              "      </allow_rule>\n"
              "      <default>DENY</default>\n"
              "    </grant>\n";
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n" +
         grants +
         "  </permissions>\n"
         "</dds>\n";
}

// clang-format on

}  // namespace

Mode mode_from_string(const std::string& value, const std::string& what) {
  if (value == "none") return Mode::None;
  if (value == "sign") return Mode::Sign;
  if (value == "encrypt") return Mode::Encrypt;
  throw std::invalid_argument(what + " = \"" + value + "\": expected none, sign or encrypt");
}

const char* to_string(Mode m) {
  switch (m) {
    case Mode::None:
      return "none";
    case Mode::Sign:
      return "sign";
    case Mode::Encrypt:
      return "encrypt";
  }
  return "none";
}

Access orchestrator_access(const std::map<std::string, Access>& members) {
  Access a;
  a.publish = {lockstep::kTopicGrant, scole::kTopicSwapReply};
  a.subscribe = {lockstep::kTopicStatus, scole::kTopicSwapRequest};
  // It records what the members write (the design model aside, it reads every output).
  for (const auto& [name, m] : members)
    for (const auto& t : m.publish)
      if (t != lockstep::kTopicGrant) a.subscribe.insert(t);
  return a;
}

Access swap_access() {
  Access a;
  a.publish = {scole::kTopicSwapRequest};
  a.subscribe = {scole::kTopicSwapReply};
  return a;
}

void write_run_security(const std::string& dir, Mode mode, int domain, const std::string& run_id,
                        const std::map<std::string, Access>& access, bool mixed) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::remove_all(dir, ec);  // the files of an earlier run in the same directory
  fs::create_directories(fs::path(dir).parent_path(), ec);
  make_private_dir(dir);
  make_private_dir(dir + "/ca");
  const Key ca_key = new_key();
  const Cert ca = make_cert({{"CN", "SCOLE run CA"}}, ca_key.get(), nullptr, ca_key.get(), 1);
  const std::string ca_pem = pem_of(ca.get());
  write_private(dir + "/ca/identity_ca.pem", ca_pem);
  write_private(dir + "/ca/ca_key.pem", pem_of(ca_key.get()));
  write_private(dir + "/ca/run_id", run_id + "\n");
  const std::string gov = smime_signed(governance(mode, domain, mixed), ca.get(), ca_key.get());
  long serial = 2;
  for (const auto& [name, a] : access) {
    const std::string d = dir + "/" + name;
    make_private_dir(d);
    // One key, a certificate for each vendor (vendor_subject), one grant for each.
    const Key key = new_key();
    const Cert cyclone = make_cert(vendor_subject(name, dds::Vendor::Cyclone), key.get(), ca.get(),
                                   ca_key.get(), serial++);
    const Cert fastdds = make_cert(vendor_subject(name, dds::Vendor::FastDds), key.get(), ca.get(),
                                   ca_key.get(), serial++);
    write_private(d + "/identity_ca.pem", ca_pem);
    write_private(d + "/permissions_ca.pem", ca_pem);
    write_private(d + "/identity.pem", pem_of(cyclone.get()));
    write_private(d + "/identity_fastdds.pem", pem_of(fastdds.get()));
    write_private(d + "/identity_key.pem", pem_of(key.get()));
    write_private(d + "/governance.p7s", gov);
    const std::string doc = permissions(
        name, {rfc2253_subject(cyclone.get()), rfc2253_subject(fastdds.get())}, a, domain);
    write_private(d + "/permissions.p7s", smime_signed(doc, ca.get(), ca_key.get()));
  }
}

}  // namespace scole::secure
