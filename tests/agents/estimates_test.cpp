#include "agents/estimates.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "agents/factory_map.hpp"

namespace roboclean {
namespace {

FactoryMap bundled_factory() {
  std::ifstream in(std::string(ROBOCLEAN_SOURCE_DIR) + "/config/factory.map");
  std::stringstream text;
  text << in.rdbuf();
  auto map = parse_factory_map(text.str(), "factory.map");
  EXPECT_TRUE(map) << map.error().message;
  return std::move(*map);
}

TEST(Estimates, PaperZoneTwoCleanTime) {
  EXPECT_EQ(Estimator::clean_time(Rect{13, 11, 45, 19}), 2560);
  EXPECT_EQ(Estimator::clean_time(Rect{0, 9, 8, 30}), 1680);
}

TEST(Estimates, MoveTimeIsPositionToBasePlusBaseToZone) {
  auto map = parse_factory_map("6 3 1 0\nBEEEEE\nEEOEEE\nEEOEEE\n", "t");
  ASSERT_TRUE(map);
  Estimator est(map->grid);
  // From the base (0,0) to the zone's first cell (3,1): 3 right, 1 down.
  auto at_base = est.estimate({0, 0}, 0, Rect{3, 1, 6, 3});
  ASSERT_TRUE(at_base);
  EXPECT_EQ(at_base->move, 4);
  EXPECT_EQ(at_base->clean, 60);
  // A robot at (1,2) first goes home (3 cells), then out again.
  auto away = est.estimate({1, 2}, 0, Rect{3, 1, 6, 3});
  ASSERT_TRUE(away);
  EXPECT_EQ(away->move, 3 + 4);
}

TEST(Estimates, BundledFactoryMatchesThePapersBidsForRobotOne) {
  FactoryMap map = bundled_factory();
  Estimator est(map.grid);
  EXPECT_EQ(est.base_to_zone(0, Rect{13, 11, 45, 19}), 14);  // paper eq. 2: 14 + 2560
  EXPECT_EQ(est.base_to_zone(0, Rect{0, 9, 8, 30}), 7);      // paper eq. 3: 7 + 2880
}

TEST(Estimates, UnreachableZoneIsAnErrorNotALoop) {
  auto map = parse_factory_map("5 1 1 0\nBEOEE\n", "t");
  ASSERT_TRUE(map);
  Estimator est(map->grid);
  auto e = est.estimate({0, 0}, 0, Rect{3, 0, 5, 1});
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, Errc::Invalid);
  EXPECT_NE(e.error().message.find("cannot be reached"), std::string::npos);
  EXPECT_FALSE(est.estimate({0, 0}, 0, Rect{2, 0, 3, 1}));  // only an obstacle
  EXPECT_FALSE(est.estimate({0, 0}, 5, Rect{0, 0, 1, 1}));  // no such base
}

}  // namespace
}  // namespace roboclean
