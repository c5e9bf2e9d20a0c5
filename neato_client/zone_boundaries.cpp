// Zones changed at run time, on the robot: the boundary that cleans a zone follows its
// rectangle. setMapBoundaries replaces a map's whole list, so the list is read, the one
// boundary changed in place (its id, colour and other fields kept) and written back.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "neato_client/neato_client.hpp"

namespace roboclean::neato {

using nlohmann::json;

Result<bool> NeatoClient::update_zone(RobotId id, const Zone& zone) {
  auto r = robot(id);
  if (!r) return std::unexpected(r.error());
  auto updated = update_boundary(id, *r, zone);
  std::lock_guard g(mutex_);
  if (updated) {
    stale_boundaries_.erase({r->serial, zone.id});
  } else {
    stale_boundaries_.insert({r->serial, zone.id});
  }
  return updated;
}

Result<bool> NeatoClient::update_boundary(RobotId id, const NeatoRobot& robot, const Zone& zone) {
  if (!config_.factory_map)
    return fail(Errc::Unsupported, "updating boundaries needs the factory map in the config");
  std::optional<ZoneBinding> bound;
  {
    std::lock_guard g(mutex_);
    for (const auto& b : bindings_)
      if (b.zone == zone.id && b.serial == robot.serial) bound = b;
  }
  std::string map_id;
  if (bound) {
    map_id = bound->map_id;
  } else if (config_.create_boundaries) {
    // Perhaps made in an earlier run: look for it on the robot's map by name.
    auto maps = beehive_.persistent_maps(robot.serial);
    if (!maps) return std::unexpected(maps.error());
    if (maps->empty()) return false;
    map_id = maps->front().id;
  } else {
    return false;  // no boundary of this zone on this robot
  }
  auto list = get_map_boundaries(id, map_id);
  if (!list) return std::unexpected(list.error());
  json all = *list;
  bool found = false, changed = false;
  for (auto& b : all) {
    if (!b.is_object()) continue;
    auto bid = b.find("id");
    auto name = b.find("name");
    const bool by_id = bound && bid != b.end() && bid->is_string() && *bid == bound->boundary_id;
    const bool ours = name != b.end() && name->is_string() &&
                      is_zone_boundary_name(name->get_ref<const std::string&>(), zone.id);
    if (!by_id && (bound || !ours)) continue;
    found = true;
    // An operator's boundary (configured for the zone) keeps its name; ours follows the zone.
    changed = fit_boundary(b, zone, config_.factory_map->grid, ours) || changed;
  }
  if (!found) {
    if (bound && config_.create_boundaries && bound->boundary_id.size() > 0) {
      // Gone from the robot: forget it; the next clean makes it anew with the new rectangle.
      std::lock_guard g(mutex_);
      std::erase(bindings_, *bound);
    }
    return false;
  }
  if (!changed) return false;
  if (auto reply = set_map_boundaries(id, map_id, all); !reply)
    return std::unexpected(reply.error());
  spdlog::info("neato: boundary of zone {} on robot {} now covers [{}, {}, {}, {}]", zone.id,
               robot.serial, zone.rect.x0, zone.rect.y0, zone.rect.x1, zone.rect.y1);
  return true;
}

}  // namespace roboclean::neato
