// Zones in TOML: [[zones]] tables with id, name, aliases and rect = [X, Y, X1, Y1].
#pragma once

#include <toml++/toml.h>

#include <string>
#include <vector>

#include "agents/grid.hpp"
#include "agents/zone.hpp"
#include "base/result.hpp"
#include "daemon/config/toml_errors.hpp"

namespace roboclean::config {

// Reads the `zones` array of a parsed document (absent = no zones); problems go to `errors`.
// When `grid` is given, each zone is also checked against the map.
std::vector<Zone> parse_zones(const toml::table& root, const Grid* grid, ErrorList& errors);

// Loads a zones file (a TOML document with [[zones]]).
Result<std::vector<Zone>> load_zones_file(const std::string& path, const Grid* grid);

}  // namespace roboclean::config
