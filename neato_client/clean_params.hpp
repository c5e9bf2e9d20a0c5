// startCleaning parameters per advertised service version (neato-api.md §4.2) and zone
// rectangles as map boundaries (§6).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "agents/grid.hpp"
#include "agents/zone.hpp"
#include "base/result.hpp"
#include "neato_client/neato_config.hpp"

namespace roboclean::neato {

using Services = std::map<std::string, std::string>;

// A whole-floor clean (category 2) for the robot's houseCleaning version.
Result<nlohmann::json> house_clean_params(const Services& services, int32_t mode,
                                          int32_t navigation);

// A zone clean (category 4) through @p binding; needs houseCleaning basic-4 or advanced-4.
Result<nlohmann::json> zone_clean_params(const Services& services, const ZoneBinding& binding,
                                         int32_t mode, int32_t navigation);

// The name RoboClean gives the boundaries it creates, so that it can find them again.
std::string boundary_name(const Zone& zone);

// A polygon boundary covering @p zone, vertices normalised to the map (x / width, y / height).
// The normalisation basis of real floor plans is not documented (neato-api.md §11): this is
// right for maps that RoboClean's own server serves, and an assumption for real robots.
nlohmann::json zone_boundary(const Zone& zone, const Grid& grid);

// Whether @p name is one RoboClean gave zone @p id's boundary, under any name of the zone
// ("RoboClean 5" or "RoboClean 5 Dock"), so a renamed zone finds its boundary again.
bool is_zone_boundary_name(std::string_view name, ZoneId id);

// Brings boundary @p b in line with @p zone: its vertices and relevancy point, and its name when
// @p rename (a boundary RoboClean made; an operator's own keeps its name). Other fields stay.
// @returns whether anything changed.
bool fit_boundary(nlohmann::json& b, const Zone& zone, const Grid& grid, bool rename);

}  // namespace roboclean::neato
