#include "neato_client/clean_params.hpp"

#include <cmath>

namespace roboclean::neato {

using nlohmann::json;

namespace {
std::string version(const Services& services, const char* name) {
  auto it = services.find(name);
  return it == services.end() ? "" : it->second;
}
}  // namespace

Result<json> house_clean_params(const Services& services, int32_t mode, int32_t navigation) {
  const std::string v = version(services, "houseCleaning");
  if (v == "basic-1") return json{{"category", 2}, {"mode", mode}, {"modifier", 1}};
  if (v == "minimal-2") return json{{"category", 2}, {"navigationMode", navigation}};
  if (v == "basic-2")
    return json{{"category", 2}, {"mode", mode}, {"modifier", 1}, {"navigationMode", navigation}};
  if (v == "basic-3" || v == "basic-4" || v == "advanced-4")
    return json{{"category", 2}, {"mode", mode}, {"navigationMode", navigation}};
  return fail(Errc::Unsupported, v.empty() ? "the robot advertises no houseCleaning service"
                                           : "unknown houseCleaning version '" + v + "'");
}

Result<json> zone_clean_params(const Services& services, const ZoneBinding& binding, int32_t mode,
                               int32_t navigation) {
  const std::string v = version(services, "houseCleaning");
  json p = {{"category", 4}, {"mode", mode}, {"navigationMode", navigation}};
  // Which of mapId and boundaryId the robot needs is not confirmed: send both.
  if (!binding.map_id.empty()) p["mapId"] = binding.map_id;
  if (v == "basic-4") {
    p["boundaryId"] = binding.boundary_id;
    return p;
  }
  if (v == "advanced-4") {
    p["boundaryIds"] = json::array({binding.boundary_id});
    return p;
  }
  return fail(Errc::Unsupported,
              "zone cleaning needs houseCleaning basic-4 or advanced-4; the robot advertises '" +
                  (v.empty() ? std::string("nothing") : v) + "'");
}

std::string boundary_name(const Zone& zone) {
  return "RoboClean " + std::to_string(zone.id) + (zone.name.empty() ? "" : " " + zone.name);
}

json zone_boundary(const Zone& zone, const Grid& grid) {
  auto nx = [&](int32_t x) { return std::round(x * 10000.0 / grid.width()) / 10000.0; };
  auto ny = [&](int32_t y) { return std::round(y * 10000.0 / grid.height()) / 10000.0; };
  const Rect& r = zone.rect;
  return json{{"type", "polygon"},
              {"name", boundary_name(zone)},
              {"color", "#4A90D9"},
              {"enabled", true},
              {"vertices",
               json::array({json::array({nx(r.x0), ny(r.y0)}), json::array({nx(r.x1), ny(r.y0)}),
                            json::array({nx(r.x1), ny(r.y1)}), json::array({nx(r.x0), ny(r.y1)})})},
              {"relevancy", json::array({(nx(r.x0) + nx(r.x1)) / 2, (ny(r.y0) + ny(r.y1)) / 2})}};
}

bool is_zone_boundary_name(std::string_view name, ZoneId id) {
  const std::string stem = "RoboClean " + std::to_string(id);
  return name == stem ||
         (name.starts_with(stem) && name.size() > stem.size() && name[stem.size()] == ' ');
}

bool fit_boundary(json& b, const Zone& zone, const Grid& grid, bool rename) {
  if (!b.is_object()) return false;
  const json want = zone_boundary(zone, grid);
  bool changed = false;
  for (const char* key : {"vertices", "relevancy"}) {
    if (!b.contains(key) || b[key] != want[key]) {
      b[key] = want[key];
      changed = true;
    }
  }
  if (rename && b.value("name", json()) != want["name"]) {
    b["name"] = want["name"];
    changed = true;
  }
  return changed;
}

}  // namespace roboclean::neato
