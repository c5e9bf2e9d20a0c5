#include "daemon/config/zones_file.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "base/files.hpp"

namespace roboclean::config {

std::vector<Zone> parse_zones(const toml::table& root, const Grid* grid, ErrorList& errors) {
  std::vector<Zone> zones;
  const toml::node* node = root.get("zones");
  if (node == nullptr) return zones;
  const toml::array* array = node->as_array();
  if (array == nullptr) {
    errors.add(*node, "zones", "must be an array of tables ([[zones]])");
    return zones;
  }
  std::set<ZoneId> ids;
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::node& item = (*array)[i];
    std::string path = fmt::format("zones[{}]", i);
    const toml::table* t = item.as_table();
    if (t == nullptr) {
      errors.add(item, path, "must be a table");
      continue;
    }
    reject_unknown_keys(*t, {"id", "name", "aliases", "rect"}, path, errors);
    Zone zone;
    auto id = read_int(*t, "id", path, errors);
    auto name = read_string(*t, "name", path, errors, false);
    if (id) {
      zone.id = *id;
      if (!ids.insert(*id).second) errors.add(*t->get("id"), path + ".id", "duplicate zone id");
    }
    zone.name = name.value_or(fmt::format("Zone {}", zone.id));
    bool ok = id.has_value();
    if (const toml::node* aliases = t->get("aliases")) {
      const toml::array* list = aliases->as_array();
      if (list == nullptr) {
        errors.add(*aliases, path + ".aliases", "must be an array of strings");
        ok = false;
      } else {
        for (const auto& a : *list) {
          if (auto s = a.value<std::string>(); s && a.is_string()) {
            zone.aliases.push_back(*s);
          } else {
            errors.add(a, path + ".aliases", "must be an array of strings");
            ok = false;
          }
        }
      }
    }
    if (const toml::node* rect = t->get("rect"); rect == nullptr) {
      errors.add(*t, path + ".rect", "missing (rect = [X, Y, X1, Y1] is required)");
      ok = false;
    } else if (auto r = rect_value(*rect); !r) {
      errors.add(*rect, path + ".rect", r.error());
      ok = false;
    } else {
      zone.rect = *r;
      if (grid != nullptr) {
        if (auto valid = validate_zone(zone, *grid); !valid) {
          errors.add(*rect, path + ".rect", valid.error().message);
          ok = false;
        }
      }
    }
    if (ok) zones.push_back(std::move(zone));
  }
  return zones;
}

Result<std::vector<Zone>> load_zones_file(const std::string& path, const Grid* grid) {
  auto text = read_text_file(path);
  if (!text) return std::unexpected(text.error());
  auto parsed = parse_toml(*text, path);
  if (!parsed) return std::unexpected(parsed.error());
  ErrorList errors(path);
  reject_unknown_keys(*parsed, {"zones"}, "", errors);
  auto zones = parse_zones(*parsed, grid, errors);
  if (!errors.empty()) return fail(Errc::Invalid, errors.joined());
  return zones;
}

}  // namespace roboclean::config
