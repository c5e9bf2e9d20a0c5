// The control API's JSON shapes (documented in daemon/api/README.md).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "agents/fleet.hpp"
#include "daemon/store/store.hpp"

namespace roboclean::api {

// ISO 8601 in UTC with milliseconds: "2024-05-01T06:00:00.000Z".
std::string format_time(TimePoint t);
std::optional<TimePoint> parse_time(std::string_view text);

nlohmann::json to_json(const Zone& zone);
nlohmann::json to_json(const TaskRecord& task);
nlohmann::json to_json(const RobotView& robot);
nlohmann::json to_json(const AuctionRecord& auction);
// An auction as the event log and the event stream carry it: the decision, how many robots
// proposed and refused, and the `lowest` bids, lowest first. With a thousand robots the whole
// list (to_json, GET /api/v1/auctions) is some 30 KB an auction.
nlohmann::json auction_event_json(const AuctionRecord& auction, size_t lowest = 8);
nlohmann::json to_json(const store::AllergenAlert& alert);
nlohmann::json to_json(const store::TaskHistoryEntry& entry);
// The spectrum and class limits an alert keeps (null when it has none).
nlohmann::json alert_evidence(const store::AllergenAlert& alert);

// A zone from a request body; the error says which field is wrong.
Result<Zone> zone_from_json(const nlohmann::json& body);

}  // namespace roboclean::api
