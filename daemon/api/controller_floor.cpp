// GET /api/v1/floor: the live floor for the dashboard. On the simulator: every robot's cell,
// dirt, allergen spills and recently cleaned cells, and (?route=ID) one robot's way ahead.
// Real robots report no position; then "exact" is false and the dashboard places them from
// what their state says (docked, or in zone N).
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "daemon/api/controller.hpp"
#include "daemon/api/handler_support.hpp"

namespace roboclean::api {
namespace {

using nlohmann::json;

constexpr size_t kMaxRoute = 50'000;
constexpr size_t kMaxDirtCells = 20'000;

// One bit per cell, row-major, lowest bit first; as base64 (a 200x200 floor is 6.7 KB).
std::string bitmap_base64(const std::vector<uint8_t>& cells) {
  std::vector<uint8_t> bits((cells.size() + 7) / 8, 0);
  for (size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] != 0) bits[i / 8] |= uint8_t(1u << (i % 8));
  }
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bits.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bits.size(); i += 3) {
    uint32_t n = uint32_t(bits[i]) << 16;
    if (i + 1 < bits.size()) n |= uint32_t(bits[i + 1]) << 8;
    if (i + 2 < bits.size()) n |= bits[i + 2];
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bits.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bits.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

}  // namespace

json floor_robots_json(const std::vector<FloorView::RobotSpot>& spots) {
  json robots = json::array();
  for (const auto& s : spots) {
    robots.push_back({{"id", s.robot},
                      {"x", s.cell.x},
                      {"y", s.cell.y},
                      {"phase", s.phase},
                      {"zone", s.zone ? json(*s.zone) : json()},
                      {"legs", s.legs},
                      {"beeping", s.beeping}});
  }
  return robots;
}

ApiReply Controller::floor(const ApiRequest& r) {
  Duration recent = std::chrono::hours(1);
  if (auto it = r.query.find("recent"); it != r.query.end()) {
    auto d = parse_duration(it->second);
    if (!d || *d <= Duration::zero() || *d > std::chrono::hours(24 * 7))
      return error_reply(400, "recent: must be a duration from 1s to 7d, such as 30m");
    recent = *d;
  }
  std::optional<RobotId> route_of;
  if (auto it = r.query.find("route"); it != r.query.end()) {
    auto id = to_int(it->second);
    if (!id) return error_reply(400, "route: must be a robot id");
    route_of = *id;
  }
  FloorView* floor = info_.floor;
  if (floor == nullptr) return ok({{"exact", false}, {"robots", json::array()}});
  FloorView::Layers layers = floor->layers(recent);
  json dirt = json::array();
  for (const auto& [cell, units] : layers.dirt) {
    if (dirt.size() >= kMaxDirtCells) break;
    dirt.push_back({cell, units});
  }
  json spills = json::array();
  for (const auto& [cell, material] : layers.spills)
    spills.push_back({cell, material});
  json out{{"exact", true},
           {"width", layers.width},
           {"height", layers.height},
           {"robots", floor_robots_json(floor->robot_spots())},
           {"cleaned", bitmap_base64(layers.cleaned)},
           {"recent", format_duration(recent)},
           {"dirt", dirt},
           {"spills", spills}};
  if (route_of) {
    json cells = json::array();
    for (const Cell& c : floor->route_ahead(*route_of, kMaxRoute))
      cells.push_back({c.x, c.y});
    out["route"] = {{"robot", *route_of}, {"cells", cells}};
  }
  return ok(out);
}

}  // namespace roboclean::api
