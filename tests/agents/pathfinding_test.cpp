#include "agents/pathfinding.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <string>

#include "agents/factory_map.hpp"

namespace roboclean {
namespace {

Grid grid_of(std::string_view rows_text, int robots = 1) {
  auto map = parse_factory_map(rows_text, "t");
  EXPECT_TRUE(map) << (map ? "" : map.error().message);
  (void)robots;
  return map->grid;
}

TEST(Pathfinding, StraightLineOnOpenFloor) {
  Grid g = grid_of("5 1 1 0\nBEEEE\n");
  RouteFinder routes(g);
  EXPECT_EQ(routes.distance({0, 0}, {4, 0}), 4);
  auto r = routes.route({0, 0}, {4, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->size(), 4U);
  EXPECT_EQ(r->back(), (Cell{4, 0}));
}

TEST(Pathfinding, GoesAroundObstacles) {
  // The wall forces a detour through the gap on the bottom row.
  Grid g = grid_of("5 3 1 0\nBEOEE\nEEOEE\nEEEEE\n");
  RouteFinder routes(g);
  EXPECT_EQ(routes.distance({0, 0}, {4, 0}), 8);
  auto field = distance_field(g, {0, 0});
  EXPECT_EQ(field[g.index({4, 0})], 8);
  auto r = routes.route({0, 0}, {4, 0});
  ASSERT_TRUE(r);
  for (size_t i = 0; i < r->size(); ++i) {
    Cell prev = i == 0 ? Cell{0, 0} : (*r)[i - 1];
    EXPECT_EQ(manhattan(prev, (*r)[i]), 1);
    EXPECT_NE(g.at((*r)[i]), CellKind::Obstacle);
  }
}

TEST(Pathfinding, UnreachableAndBlockedCells) {
  Grid g = grid_of("5 3 1 0\nBEOEE\nEEOEE\nEEOEE\n");
  RouteFinder routes(g);
  EXPECT_FALSE(routes.distance({0, 0}, {4, 0}));
  EXPECT_FALSE(routes.distance({0, 0}, {2, 0}));  // an obstacle cell
  EXPECT_EQ(distance_field(g, {0, 0})[g.index({3, 1})], kUnreachable);
  EXPECT_EQ(routes.distance({1, 1}, {1, 1}), 0);
}

TEST(Pathfinding, AStarMatchesBreadthFirstEverywhere) {
  Grid g = grid_of(
      "8 6 1 0\n"
      "BEEOEEEE\n"
      "EOEOEOOE\n"
      "EOEEEOEE\n"
      "EOOOEOEO\n"
      "EEEOEEEE\n"
      "OOEEEOEE\n");
  RouteFinder routes(g);
  auto field = distance_field(g, {0, 0});
  for (size_t i = 0; i < g.cell_count(); ++i) {
    auto d = routes.distance({0, 0}, g.cell_at(i));
    if (field[i] == kUnreachable) {
      EXPECT_FALSE(d);
    } else {
      EXPECT_EQ(d, field[i]) << to_string(g.cell_at(i));
    }
  }
}

// A floor of 3 to 2 + max cells a side with obstacles at a random density (5 % to 45 %).
struct RandomFloor {
  int32_t w, h;
  std::vector<CellKind> cells;
};
RandomFloor random_floor(std::mt19937_64& rng, int32_t max_w, int32_t max_h) {
  const int32_t w = 3 + int32_t(rng() % uint64_t(max_w)), h = 3 + int32_t(rng() % uint64_t(max_h));
  const double density = 0.05 + 0.4 * double(rng() % 100) / 100.0;
  std::vector<CellKind> cells(size_t(w) * size_t(h));
  for (CellKind& c : cells)
    c = double(rng() % 1000) / 1000.0 < density ? CellKind::Obstacle : CellKind::Empty;
  return {w, h, std::move(cells)};
}

// The reused search against a fresh field, on seeded random floors: the same distances for
// every target, search after search on one instance (its stamps must not leak between them),
// walled-off pockets, sources on obstacles and targets off the map included.
TEST(Pathfinding, TheReusedSearchMatchesAFreshFieldOnRandomFloors) {
  std::mt19937_64 rng(20261225);
  for (int floor = 0; floor < 40; ++floor) {
    const RandomFloor f = random_floor(rng, 40, 30);
    const int32_t w = f.w, h = f.h;
    const Grid g(w, h, f.cells);
    BreadthFirst search(g);
    for (int query = 0; query < 25; ++query) {
      auto random_cell = [&] {
        return Cell{int32_t(rng() % uint64_t(w + 2)) - 1, int32_t(rng() % uint64_t(h + 2)) - 1};
      };
      Cell source = random_cell();
      while (!g.contains(source))
        source = random_cell();
      std::vector<Cell> targets;
      for (size_t n = rng() % 12; n > 0; --n)
        targets.push_back(random_cell());
      const std::vector<int32_t> got = search.distances_to(source, targets);
      const std::vector<int32_t> field = distance_field(g, source);
      ASSERT_EQ(got.size(), targets.size());
      for (size_t t = 0; t < targets.size(); ++t) {
        const int32_t want = g.contains(targets[t]) ? field[g.index(targets[t])] : kUnreachable;
        ASSERT_EQ(got[t], want) << "floor " << floor << " query " << query << " from "
                                << to_string(source) << " to " << to_string(targets[t]);
      }
      EXPECT_EQ(distances_to(g, source, targets), got);
    }
  }
}

// A*'s routes against breadth-first distances on seeded random floors, with and without a
// mask of blocked cells: the same length, and every route a walk of passable neighbours.
TEST(Pathfinding, AStarRoutesAreShortestWalksOnRandomFloors) {
  std::mt19937_64 rng(20261226);
  for (int floor = 0; floor < 40; ++floor) {
    const RandomFloor f = random_floor(rng, 60, 40);
    const int32_t w = f.w, h = f.h;
    const Grid g(w, h, f.cells);
    // The mask as an obstacle for the reference, except where a route starts or ends.
    std::vector<char> blocked(g.cell_count(), 0);
    for (char& b : blocked)
      b = rng() % 10 == 0 ? 1 : 0;
    RouteFinder routes(g);
    for (int query = 0; query < 30; ++query) {
      const bool masked = query % 2 == 1;
      routes.set_blocked(masked ? &blocked : nullptr);
      const Cell from{int32_t(rng() % uint64_t(w)), int32_t(rng() % uint64_t(h))};
      const Cell to{int32_t(rng() % uint64_t(w)), int32_t(rng() % uint64_t(h))};
      std::vector<CellKind> reference = f.cells;
      if (masked) {
        for (size_t i = 0; i < reference.size(); ++i)
          if (blocked[i] != 0 && i != g.index(from) && i != g.index(to))
            reference[i] = CellKind::Obstacle;
      }
      const Grid rg(w, h, reference);
      const std::vector<int32_t> field = distance_field(rg, from);
      const int32_t want = g.passable(from) ? field[g.index(to)] : kUnreachable;
      auto route = routes.route(from, to);
      const std::string where = "floor " + std::to_string(floor) + " query " +
                                std::to_string(query) + " " + to_string(from) + " to " +
                                to_string(to);
      if (want == kUnreachable) {
        EXPECT_FALSE(route) << where;
        continue;
      }
      ASSERT_TRUE(route) << where;
      ASSERT_EQ(int32_t(route->size()), want) << where;
      Cell at = from;
      for (const Cell& c : *route) {
        ASSERT_EQ(std::abs(c.x - at.x) + std::abs(c.y - at.y), 1) << where;
        ASSERT_TRUE(rg.passable(c)) << where << " crosses " << to_string(c);
        at = c;
      }
      EXPECT_EQ(at, to) << where;
    }
  }
}

}  // namespace
}  // namespace roboclean
