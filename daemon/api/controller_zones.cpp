// Zones at run time: list, add (POST creates), replace (PUT), delete. The fleet validates a
// zone and goes first; the store follows, and a refused write is undone in the fleet, so both
// always agree. A changed rectangle reaches Neato robots through the service's zone observer.
#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "daemon/api/controller.hpp"
#include "daemon/api/handler_support.hpp"
#include "daemon/api/json.hpp"

namespace roboclean::api {

using nlohmann::json;

ApiReply Controller::zones(const ApiRequest&) {
  json out = json::array();
  for (const auto& z : fleet_.zones())
    out.push_back(to_json(z));
  return ok(out);
}

ApiReply Controller::store_zone(const Zone& zone, int status) {
  std::optional<Zone> before = zone_by_id(fleet_.zones(), zone.id);
  if (auto added = fleet_.add_zone(zone); !added) return failed(added.error());
  if (auto saved = store_.put_zone(zone); !saved) {
    // A refused write (a full disk) is undone in the fleet.
    if (before)
      (void)fleet_.add_zone(*before);
    else
      (void)fleet_.remove_zone(zone.id);
    return failed(saved.error());
  }
  return ok(to_json(zone), status);
}

ApiReply Controller::add_zone(const ApiRequest& r) {
  ApiReply reply;
  auto body = object_body(r, {"id", "name", "aliases", "rect"}, reply);
  if (!body) return reply;
  if (!body->contains("id")) {
    // The next id never used: above every zone now and every zone the store has seen (a removed
    // zone's id stays retired, so history filtered by zone never mixes two zones).
    ZoneId next = 1;
    for (const auto& z : fleet_.zones())
      next = std::max(next, z.id + 1);
    if (auto changes = store_.zone_changes()) {
      for (const auto& z : changes->added)
        next = std::max(next, z.id + 1);
      for (ZoneId id : changes->removed)
        next = std::max(next, id + 1);
    }
    (*body)["id"] = next;
  }
  auto zone = zone_from_json(*body);
  if (!zone) return failed(zone.error());
  if (zone_by_id(fleet_.zones(), zone->id)) {
    return error_reply(409, fmt::format("id: zone {} exists; change it with PUT /api/v1/zones/{}",
                                        zone->id, zone->id));
  }
  return store_zone(*zone, 201);
}

ApiReply Controller::update_zone(const ApiRequest& r) {
  ApiReply reply;
  auto id = id_param(r, reply);
  if (!id) return reply;
  auto body = object_body(r, {"id", "name", "aliases", "rect"}, reply);
  if (!body) return reply;
  if (auto given = body->find("id"); given != body->end()) {
    if (!given->is_number_integer() || given->get<int64_t>() != *id)
      return error_reply(400, fmt::format("id: must be {} as in the path, or left out", *id));
  }
  if (!zone_by_id(fleet_.zones(), *id))
    return error_reply(404, fmt::format("no zone {}; add it with POST /api/v1/zones", *id));
  (*body)["id"] = *id;
  auto zone = zone_from_json(*body);
  if (!zone) return failed(zone.error());
  return store_zone(*zone, 200);
}

ApiReply Controller::delete_zone(const ApiRequest& r) {
  ApiReply reply;
  auto id = id_param(r, reply);
  if (!id) return reply;
  std::optional<Zone> before = zone_by_id(fleet_.zones(), *id);
  if (auto removed = fleet_.remove_zone(*id); !removed) return failed(removed.error());
  if (auto saved = store_.remove_zone(*id); !saved) {
    if (before) (void)fleet_.add_zone(*before);  // a refused write leaves the zone in both
    return failed(saved.error());
  }
  return ok({{"removed", *id}});
}

}  // namespace roboclean::api
