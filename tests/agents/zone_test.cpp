#include "agents/zone.hpp"

#include <gtest/gtest.h>

#include "agents/factory_map.hpp"

namespace roboclean {
namespace {

TEST(Zone, HalfOpenArea) {
  EXPECT_EQ((Rect{13, 11, 45, 19}).area(), 256);
  EXPECT_EQ((Rect{3, 3, 3, 9}).area(), 0);
  // The width of two far int32 coordinates does not fit int32 (a fuzzer found it).
  EXPECT_EQ((Rect{-2'000'000'000, 0, 2'000'000'000, 1}).area(), 4'000'000'000);
  EXPECT_TRUE((Rect{0, 0, 2, 2}).contains({1, 1}));
  EXPECT_FALSE((Rect{0, 0, 2, 2}).contains({2, 1}));
}

TEST(Zone, ReverseSSweepSkipsObstacles) {
  auto map = parse_factory_map("4 3 1 0\nBEEE\nEOEE\nEEEE\n", "t");
  ASSERT_TRUE(map);
  auto cells = sweep_order(map->grid, Rect{1, 0, 4, 3});
  std::vector<Cell> expected = {{1, 0}, {2, 0}, {3, 0},  // left to right
                                {3, 1}, {2, 1},          // right to left, (1,1) is an obstacle
                                {1, 2}, {2, 2}, {3, 2}};
  EXPECT_EQ(cells, expected);
}

TEST(Zone, FirstFreeCellSkipsObstacles) {
  auto map = parse_factory_map("3 2 1 0\nOOB\nEEE\n", "t");
  ASSERT_TRUE(map);
  EXPECT_EQ(first_free_cell(map->grid, Rect{0, 0, 2, 2}), (Cell{1, 1}));
  EXPECT_FALSE(first_free_cell(map->grid, Rect{0, 0, 2, 1}));
}

TEST(Zone, ValidateRejectsEmptyOutsideAndAllObstacle) {
  auto map = parse_factory_map("3 2 1 0\nOOB\nEEE\n", "t");
  ASSERT_TRUE(map);
  EXPECT_FALSE(validate_zone({1, "a", {}, Rect{2, 0, 2, 2}}, map->grid));
  EXPECT_FALSE(validate_zone({1, "a", {}, Rect{0, 0, 4, 2}}, map->grid));
  auto all_obstacle = validate_zone({1, "a", {}, Rect{0, 0, 2, 1}}, map->grid);
  ASSERT_FALSE(all_obstacle);
  EXPECT_NE(all_obstacle.error().message.find("no free cell"), std::string::npos);
  EXPECT_TRUE(validate_zone({1, "a", {}, Rect{0, 0, 3, 2}}, map->grid));
}

TEST(Zone, FindByIdNameOrAlias) {
  std::vector<Zone> zones = {{1, "Oven hall", {"by the oven"}, {}},
                             {2, "Line 2", {"next to the coffee roaster"}, {}}};
  EXPECT_EQ(find_zone(zones, "2")->id, 2);
  EXPECT_EQ(find_zone(zones, "oven HALL")->id, 1);
  EXPECT_EQ(find_zone(zones, "Next to the coffee roaster")->id, 2);
  EXPECT_EQ(find_zone(zones, "the moon"), nullptr);
}

}  // namespace
}  // namespace roboclean
