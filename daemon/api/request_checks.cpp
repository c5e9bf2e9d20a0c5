#include "daemon/api/request_checks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "base/text.hpp"
#include "daemon/api/safe_text.hpp"

namespace roboclean::api {
namespace {

bool iequals(std::string_view a, std::string_view b) {
  return std::ranges::equal(
      a, b, [](unsigned char x, unsigned char y) { return std::tolower(x) == std::tolower(y); });
}

bool has_control(std::string_view s) {
  return std::ranges::any_of(s, [](unsigned char c) { return c < 0x20 || c == 0x7F; });
}

ApiReply refuse(int status, std::string message) {
  return error_reply(status, message);
}

std::optional<ApiReply> check_text(const httplib::Request& req) {
  if (!is_valid_utf8(req.path) || has_control(req.path)) {
    return refuse(400, fmt::format("path: not valid UTF-8 text: \"{}\"", quote_bytes(req.path)));
  }
  for (const auto& [key, value] : req.params) {
    if (!is_valid_utf8(key)) {
      return refuse(400, fmt::format("query: a key is not valid UTF-8: \"{}\"", quote_bytes(key)));
    }
    if (!is_valid_utf8(value)) {
      return refuse(
          400, fmt::format("{}: not valid UTF-8: \"{}\"", quote_bytes(key), quote_bytes(value)));
    }
  }
  for (const auto& [name, value] : req.headers) {
    if (!is_valid_utf8(name) || !is_valid_utf8(value)) {
      return refuse(400, fmt::format("header {}: not valid UTF-8", quote_bytes(name)));
    }
  }
  return std::nullopt;
}

std::optional<ApiReply> check_sizes(const httplib::Request& req, const RequestLimits& limits) {
  if (req.path.size() > limits.max_path) {
    return refuse(414, fmt::format("path: longer than {} bytes", limits.max_path));
  }
  size_t bytes = 0;
  for (const auto& [name, value] : req.headers)
    bytes += name.size() + value.size();
  if (req.headers.size() > limits.max_headers || bytes > limits.max_header_bytes) {
    return refuse(431, fmt::format("headers: at most {} fields and {} bytes", limits.max_headers,
                                   limits.max_header_bytes));
  }
  return std::nullopt;
}

// The body's framing, checked before httplib reads a byte of it.
std::optional<ApiReply> check_body(const httplib::Request& req, const RequestLimits& limits) {
  if (req.has_header("Transfer-Encoding")) {
    // cpp-httplib 0.11 reads a chunked body without any cap; every client of ours sends a length.
    return refuse(411, "Transfer-Encoding: not accepted; send the body with a Content-Length");
  }
  if (auto enc = req.headers.equal_range("Content-Encoding"); enc.first != enc.second) {
    for (auto it = enc.first; it != enc.second; ++it) {
      // cpp-httplib would inflate gzip or br with no cap on the result (a zip bomb).
      if (!iequals(trim_blanks(it->second), "identity")) {
        return refuse(415, "Content-Encoding: only identity is accepted");
      }
    }
  }
  if (req.get_header_value_count("Content-Length") > 1) {
    return refuse(400, "Content-Length: given more than once");
  }
  const bool has_body =
      req.method == "POST" || req.method == "PUT" || req.method == "PATCH" || req.method == "PRI";
  if (has_body && !req.has_header("Content-Length")) {
    // cpp-httplib would read such a body until the client closes, with no cap.
    return refuse(411, "Content-Length: required (curl: -d '' for an empty body)");
  }
  if (req.has_header("Content-Length")) {
    const std::string value = req.get_header_value("Content-Length");  // a copy: keep it alive
    std::string_view text = trim_blanks(value);
    bool digits = !text.empty() &&
                  std::ranges::all_of(text, [](unsigned char c) { return std::isdigit(c) != 0; });
    if (!digits) return refuse(400, "Content-Length: must be a decimal number");
    if (text.size() > 12 || std::stoull(std::string(text)) > limits.max_body) {
      return refuse(413, fmt::format("body: larger than {} bytes", limits.max_body));
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<ApiReply> check_request(const httplib::Request& req, const RequestLimits& limits,
                                      const HostCheck* hosts) {
  if (auto r = check_sizes(req, limits)) return r;
  if (auto r = check_text(req)) return r;
  if (req.get_header_value_count("Host") > 1) return refuse(400, "Host: given more than once");
  if (hosts != nullptr && req.has_header("Host") && !hosts->allows(req.get_header_value("Host"))) {
    return refuse(421, fmt::format("Host \"{}\" is not a name of this robocleand; add it to "
                                   "[api] allowed_hosts if clients really use it",
                                   quote_bytes(req.get_header_value("Host"))));
  }
  return check_body(req, limits);
}

}  // namespace roboclean::api
