// Nucleo request signing (neato-api.md §3.2-3.3).
#pragma once

#include <string>
#include <string_view>

#include "base/time.hpp"

namespace roboclean::neato {

// "Tue, 15 Sep 2015 15:25:12 GMT": RFC 1123 in English whatever the process locale.
std::string http_date(TimePoint t);

// Lowercase hex HMAC-SHA256 of @p message keyed by the bytes of @p key.
std::string hmac_sha256_hex(std::string_view key, std::string_view message);

// The hex signature of a Nucleo message: HMAC(secret, lower(serial) \n date \n body).
std::string nucleo_signature(std::string_view serial, std::string_view date, std::string_view body,
                             std::string_view secret_key);

// Parses an RFC 1123 date as http_date() writes it; false for anything else.
bool parse_http_date(std::string_view text, TimePoint& out);

}  // namespace roboclean::neato
