// Text from clients is bytes, not UTF-8: these helpers let the API check it, quote it in an
// error message, and turn JSON into text without nlohmann::json::dump() throwing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace roboclean::api {

// Well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing past U+10FFFF).
bool is_valid_utf8(std::string_view text);

// @p text fit to quote in a message: valid UTF-8 printable characters as they are, every other
// byte (invalid UTF-8, control characters, NUL) as \xNN; cut at @p max_bytes with "...".
std::string quote_bytes(std::string_view text, size_t max_bytes = 80);

// dump() that cannot throw: an invalid UTF-8 sequence becomes U+FFFD. Every body the API sends
// goes through this.
std::string safe_dump(const nlohmann::json& value);

}  // namespace roboclean::api
