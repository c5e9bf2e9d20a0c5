// roboclean map check FILE [--zones ZONES]
// roboclean map estimate FILE --robot I --zone X Y X1 Y1 [--json]
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>

#include "agents/estimates.hpp"
#include "agents/factory_map.hpp"
#include "base/files.hpp"
#include "daemon/cli/commands.hpp"
#include "daemon/config/zones_file.hpp"

namespace roboclean::cli {
Result<FactoryMap> load_map(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return std::unexpected(text.error());
  return parse_factory_map(*text, path);
}

namespace {

constexpr const char* kUsage =
    "usage: roboclean map check FILE [--zones ZONES.toml]\n"
    "       roboclean map estimate FILE --robot I --zone X Y X1 Y1 [--json]";

int check(Args& args) {
  auto zones_path = args.value("--zones");
  auto path = args.next_positional();
  if (!path) args.error("missing FILE");
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);
  auto map = load_map(*path);
  if (!map) {
    std::cerr << map.error().message << "\n";
    return kExitFailure;
  }
  const Grid& g = map->grid;
  size_t obstacles = 0;
  for (size_t i = 0; i < g.cell_count(); ++i)
    obstacles += g.at(g.cell_at(i)) == CellKind::Obstacle;
  std::cout << fmt::format("{}: ok: {}x{} cells, {} robots, {} obstacle cells, step {} ms\n", *path,
                           g.width(), g.height(), map->robot_count, obstacles, map->step_ms);
  for (size_t b = 0; b < g.bases().size(); ++b) {
    std::cout << fmt::format("  robot {} base at {}\n", b + 1, to_string(g.bases()[b]));
  }
  if (!zones_path) return kExitOk;
  auto zones = config::load_zones_file(*zones_path, &g);
  if (!zones) {
    std::cerr << zones.error().message << "\n";
    return kExitFailure;
  }
  // Every zone must be reachable from every base, or some robot could never bid on it.
  Estimator estimator(g);
  int unreachable = 0;
  for (const Zone& z : *zones) {
    for (size_t b = 0; b < g.bases().size(); ++b) {
      if (auto d = estimator.base_to_zone(b, z.rect); !d) {
        std::cerr << fmt::format("{}: zone {} ({}): {}\n", *zones_path, z.id, z.name,
                                 d.error().message);
        ++unreachable;
      }
    }
  }
  if (unreachable > 0) return kExitFailure;
  std::cout << fmt::format("{}: ok: {} zones, all reachable from every base\n", *zones_path,
                           zones->size());
  return kExitOk;
}

int estimate(Args& args) {
  bool json = args.flag("--json");
  auto robot_word = args.value("--robot");
  auto rect_words = args.values("--zone", 4);
  auto path = args.next_positional();
  if (!path) args.error("missing FILE");
  if (!robot_word) args.error("missing --robot I");
  if (!rect_words) args.error("missing --zone X Y X1 Y1");
  std::optional<long long> robot;
  long long rect[4] = {};
  if (robot_word) robot = to_integer(args, "--robot", *robot_word);
  if (rect_words) {
    for (size_t k = 0; k < 4; ++k)
      rect[k] = to_integer(args, "--zone", (*rect_words)[k]).value_or(0);
    // Checked before narrowing: 2^32 + 1 would otherwise become cell 1.
    if (std::any_of(std::begin(rect), std::end(rect),
                    [](long long v) { return v < 0 || v > kMaxMapSide; })) {
      args.error(fmt::format("--zone: coordinates are 0..{}", kMaxMapSide));
    }
  }
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);

  auto map = load_map(*path);
  if (!map) {
    std::cerr << map.error().message << "\n";
    return kExitFailure;
  }
  if (*robot < 1 || *robot > map->robot_count) {
    std::cerr << fmt::format("--robot {}: the map has robots 1..{}\n", *robot, map->robot_count);
    return kExitFailure;
  }
  Zone zone{
      0, "zone", {}, Rect{int32_t(rect[0]), int32_t(rect[1]), int32_t(rect[2]), int32_t(rect[3])}};
  if (auto valid = validate_zone(zone, map->grid); !valid) {
    std::cerr << "--zone: " << valid.error().message << "\n";
    return kExitFailure;
  }
  Estimator estimator(map->grid);
  auto e = estimator.estimate(map->grid.bases()[size_t(*robot - 1)], size_t(*robot - 1), zone.rect);
  if (!e) {
    std::cerr << e.error().message << "\n";
    return kExitFailure;
  }
  if (json) {
    std::cout << nlohmann::json{{"robot", *robot}, {"move", e->move}, {"clean", e->clean}}.dump()
              << "\n";
  } else {
    std::cout << fmt::format("robot {} zone {}: MoveTime {} + CleanTime {} = {} steps\n", *robot,
                             to_string(zone.rect), e->move, e->clean, e->move + e->clean);
  }
  return kExitOk;
}

}  // namespace

int map_command(Args& args) {
  auto sub = args.next_positional();
  if (sub == "check") return check(args);
  if (sub == "estimate") return estimate(args);
  args.error(sub ? "unknown map command '" + *sub + "'" : "missing map command");
  return usage_error(args, kUsage);
}

}  // namespace roboclean::cli
