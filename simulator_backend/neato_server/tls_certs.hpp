// Throwaway TLS material for local HTTPS servers: a CA and a server certificate signed by it.
#pragma once

#include <string>
#include <vector>

#include "base/result.hpp"

namespace roboclean::sim {

struct TlsMaterial {
  std::string ca_pem;    // what clients trust (CURLOPT_CAINFO)
  std::string cert_pem;  // the server's certificate
  std::string key_pem;   // the server's private key
};

// A fresh P-256 CA and a server certificate for @p names ("localhost", "127.0.0.1", ...),
// valid from an hour ago for @p days.
Result<TlsMaterial> make_tls_material(const std::vector<std::string>& names, int days = 7);

// Writes ca.pem, cert.pem and key.pem (mode 0600) into @p dir.
Result<void> write_tls_files(const std::string& dir, const TlsMaterial& tls);

// The CURLOPT_PINNEDPUBLICKEY form of a certificate's public key: "sha256//<base64>".
Result<std::string> public_key_pin(const std::string& cert_pem);

// Lowercase hex HMAC-SHA256 (the server's own, independent of the client's).
std::string hmac_hex(const std::string& key, const std::string& message);

}  // namespace roboclean::sim
