#include "daemon/api/handler_support.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>

#include "daemon/api/safe_text.hpp"

namespace roboclean::api {

using nlohmann::json;

ApiReply ok(const json& body, int status) {
  return {status, safe_dump(body)};
}
ApiReply failed(const Error& e) {
  return error_reply(status_for(e.code), e.message);
}

std::optional<Zone> zone_by_id(const std::vector<Zone>& zones, ZoneId id) {
  for (const auto& z : zones)
    if (z.id == id) return z;
  return std::nullopt;
}

std::optional<int64_t> to_int(std::string_view s) {
  int64_t v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<json> object_body(const ApiRequest& r,
                                std::initializer_list<std::string_view> allowed, ApiReply& reply) {
  json body = json::parse(r.body, nullptr, false);
  if (body.is_discarded() || !body.is_object()) {
    reply = error_reply(400, "body: must be a JSON object");
    return std::nullopt;
  }
  for (const auto& [key, value] : body.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      reply = error_reply(400, fmt::format("{}: unknown field", key));
      return std::nullopt;
    }
  }
  return body;
}

std::optional<int64_t> id_param(const ApiRequest& r, ApiReply& reply) {
  auto it = r.params.find("id");
  auto id = it != r.params.end() ? to_int(it->second) : std::nullopt;
  if (!id) reply = error_reply(400, "id: must be an integer");
  return id;
}

size_t limit_param(const ApiRequest& r, size_t fallback, ApiReply& reply, bool& bad) {
  auto it = r.query.find("limit");
  if (it == r.query.end()) return fallback;
  auto v = to_int(it->second);
  if (!v || *v < 1 || *v > 100'000) {
    reply = error_reply(400, "limit: must be an integer from 1 to 100000");
    bad = true;
    return fallback;
  }
  return size_t(*v);
}

}  // namespace roboclean::api
