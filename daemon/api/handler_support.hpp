// What every group of the Controller's handlers shares: replies, and reading ids, limits and
// JSON bodies with errors that name the field.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "agents/zone.hpp"
#include "base/result.hpp"
#include "daemon/api/controller.hpp"

namespace roboclean::api {

ApiReply ok(const nlohmann::json& body, int status = 200);
ApiReply failed(const Error& e);
std::optional<Zone> zone_by_id(const std::vector<Zone>& zones, ZoneId id);
std::optional<int64_t> to_int(std::string_view s);
// The body as a JSON object with only `allowed` keys; nullopt + reply on a problem.
std::optional<nlohmann::json> object_body(const ApiRequest& r,
                                          std::initializer_list<std::string_view> allowed,
                                          ApiReply& reply);
std::optional<int64_t> id_param(const ApiRequest& r, ApiReply& reply);
size_t limit_param(const ApiRequest& r, size_t fallback, ApiReply& reply, bool& bad);

}  // namespace roboclean::api
