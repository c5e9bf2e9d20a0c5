#include "simulator_backend/neato_server/tls_certs.hpp"

#include <fcntl.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/pem.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <memory>

namespace roboclean::sim {
namespace {

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;

bool add_ext(X509* cert, X509* issuer, int nid, const std::string& value) {
  X509V3_CTX ctx;
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value.c_str());
  if (ext == nullptr) return false;
  const bool ok = X509_add_ext(cert, ext, -1) == 1;
  X509_EXTENSION_free(ext);
  return ok;
}

Cert make_cert(EVP_PKEY* key, const char* cn, X509* issuer, EVP_PKEY* issuer_key, long serial,
               int days) {
  Cert cert(X509_new());
  X509_set_version(cert.get(), 2);
  ASN1_INTEGER_set(X509_get_serialNumber(cert.get()), serial);
  X509_gmtime_adj(X509_getm_notBefore(cert.get()), -3600);
  X509_gmtime_adj(X509_getm_notAfter(cert.get()), long(days) * 86400);
  X509_set_pubkey(cert.get(), key);
  X509_NAME* name = X509_get_subject_name(cert.get());
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>("RoboClean test"), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC, reinterpret_cast<const unsigned char*>(cn),
                             -1, -1, 0);
  X509_set_issuer_name(cert.get(), issuer ? X509_get_subject_name(issuer) : name);
  (void)issuer_key;
  return cert;
}

std::string pem(X509* cert) {
  Bio bio(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(bio.get(), cert);
  char* data = nullptr;
  long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, size_t(n));
}

std::string pem(EVP_PKEY* key) {
  Bio bio(BIO_new(BIO_s_mem()));
  PEM_write_bio_PrivateKey(bio.get(), key, nullptr, nullptr, 0, nullptr, nullptr);
  char* data = nullptr;
  long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, size_t(n));
}

Result<void> write_file(const std::string& path, const std::string& text, mode_t mode) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) return fail(Errc::Io, path + ": cannot write");
  ::fchmod(fd, mode);
  const bool ok = ::write(fd, text.data(), text.size()) == ssize_t(text.size());
  ::close(fd);
  if (!ok) return fail(Errc::Io, path + ": short write");
  return {};
}

}  // namespace

Result<TlsMaterial> make_tls_material(const std::vector<std::string>& names, int days) {
  Key ca_key(EVP_EC_gen("P-256"));
  Key leaf_key(EVP_EC_gen("P-256"));
  if (!ca_key || !leaf_key) return fail(Errc::Io, "cannot generate EC keys");
  Cert ca = make_cert(ca_key.get(), "RoboClean test CA", nullptr, nullptr, 1, days);
  bool ok = add_ext(ca.get(), ca.get(), NID_basic_constraints, "critical,CA:TRUE") &&
            add_ext(ca.get(), ca.get(), NID_key_usage, "critical,keyCertSign,cRLSign") &&
            add_ext(ca.get(), ca.get(), NID_subject_key_identifier, "hash") &&
            X509_sign(ca.get(), ca_key.get(), EVP_sha256()) > 0;
  std::string san;
  for (const auto& n : names) {
    const bool ip = !n.empty() && (std::isdigit(static_cast<unsigned char>(n[0])) || n[0] == ':');
    san += (san.empty() ? "" : ",") + std::string(ip ? "IP:" : "DNS:") + n;
  }
  const std::string cn = names.empty() ? "localhost" : names.front();
  Cert leaf = make_cert(leaf_key.get(), cn.c_str(), ca.get(), ca_key.get(), 2, days);
  ok = ok && add_ext(leaf.get(), ca.get(), NID_basic_constraints, "critical,CA:FALSE") &&
       add_ext(leaf.get(), ca.get(), NID_key_usage, "critical,digitalSignature") &&
       add_ext(leaf.get(), ca.get(), NID_ext_key_usage, "serverAuth") &&
       add_ext(leaf.get(), ca.get(), NID_authority_key_identifier, "keyid") &&
       (san.empty() || add_ext(leaf.get(), ca.get(), NID_subject_alt_name, san)) &&
       X509_sign(leaf.get(), ca_key.get(), EVP_sha256()) > 0;
  if (!ok) return fail(Errc::Io, "cannot build the test certificates");
  return TlsMaterial{pem(ca.get()), pem(leaf.get()), pem(leaf_key.get())};
}

Result<void> write_tls_files(const std::string& dir, const TlsMaterial& tls) {
  if (auto r = write_file(dir + "/ca.pem", tls.ca_pem, 0644); !r) return r;
  if (auto r = write_file(dir + "/cert.pem", tls.cert_pem, 0644); !r) return r;
  return write_file(dir + "/key.pem", tls.key_pem, 0600);
}

Result<std::string> public_key_pin(const std::string& cert_pem) {
  Bio bio(BIO_new_mem_buf(cert_pem.data(), int(cert_pem.size())));
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) return fail(Errc::Invalid, "not a PEM certificate");
  unsigned char* der = nullptr;
  const int len = i2d_X509_PUBKEY(X509_get_X509_PUBKEY(cert.get()), &der);
  if (len <= 0) return fail(Errc::Invalid, "cannot encode the public key");
  unsigned char digest[32];
  EVP_Digest(der, size_t(len), digest, nullptr, EVP_sha256(), nullptr);
  OPENSSL_free(der);
  unsigned char b64[64];
  const int n = EVP_EncodeBlock(b64, digest, sizeof digest);
  return "sha256//" + std::string(reinterpret_cast<char*>(b64), size_t(n));
}

std::string hmac_hex(const std::string& key, const std::string& message) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  HMAC(EVP_sha256(), key.data(), int(key.size()),
       reinterpret_cast<const unsigned char*>(message.data()), message.size(), digest, &len);
  std::string out;
  char buf[3];
  for (unsigned int i = 0; i < len; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", digest[i]);
    out += buf;
  }
  return out;
}

}  // namespace roboclean::sim
