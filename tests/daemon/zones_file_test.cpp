#include "daemon/config/zones_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "agents/factory_map.hpp"

namespace roboclean::config {
namespace {

using ::testing::HasSubstr;

std::string write(const std::string& name, const std::string& text) {
  std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ZonesFile, LoadsIdsNamesAliasesAndRects) {
  auto zones =
      load_zones_file(std::string(ROBOCLEAN_SOURCE_DIR) + "/config/factory.zones.toml", nullptr);
  ASSERT_TRUE(zones) << zones.error().message;
  ASSERT_GE(zones->size(), 4U);
  EXPECT_EQ((*zones)[1].rect, (Rect{13, 11, 45, 19}));
  EXPECT_EQ((*zones)[1].aliases[0], "next to the coffee roaster");
}

TEST(ZonesFile, ReportsEveryErrorWithLineColumnAndKey) {
  std::string path = write("z.toml",
                           "[[zones]]\n"
                           "id = 1\n"
                           "rect = [1, 2, 3]\n"
                           "colour = \"red\"\n"
                           "[[zones]]\n"
                           "id = \"two\"\n"
                           "rect = [0, 0, 2, 2]\n");
  auto zones = load_zones_file(path, nullptr);
  ASSERT_FALSE(zones);
  const std::string& m = zones.error().message;
  EXPECT_THAT(m, HasSubstr(path + ":3:8: zones[0].rect: must be four integers"));
  EXPECT_THAT(m, HasSubstr(path + ":4:1: zones[0].colour: unknown key"));
  EXPECT_THAT(m, HasSubstr(path + ":6:6: zones[1].id: must be an integer"));
}

TEST(ZonesFile, CoordinatesBeyondAnyMapAreRejectedNotWrapped) {
  // 2^32 would become 0 if narrowed to int32: the zone would silently move to another place.
  std::string path = write("z4.toml",
                           "[[zones]]\n"
                           "id = 1\n"
                           "rect = [4294967296, 0, 4294967298, 2]\n"
                           "[[zones]]\n"
                           "id = 2\n"
                           "rect = [-2000000000, 0, 2000000000, 1]\n");
  auto zones = load_zones_file(path, nullptr);
  ASSERT_FALSE(zones);
  const std::string& m = zones.error().message;
  EXPECT_THAT(m, HasSubstr(path + ":3:8: zones[0].rect: 4294967296 is out of range: coordinates "
                                  "are 0..10000"));
  EXPECT_THAT(m, HasSubstr(path + ":6:8: zones[1].rect: -2000000000 is out of range"));
}

TEST(ZonesFile, ChecksZonesAgainstTheMap) {
  auto map = parse_factory_map("3 2 1 0\nBEE\nEEE\n", "t");
  std::string path = write("z2.toml", "[[zones]]\nid = 1\nrect = [0, 0, 9, 9]\n");
  auto zones = load_zones_file(path, &map->grid);
  ASSERT_FALSE(zones);
  EXPECT_THAT(zones.error().message, HasSubstr("lies outside the 3x2 map"));
}

TEST(ZonesFile, SyntaxErrorNamesThePlace) {
  std::string path = write("z3.toml", "[[zones]]\nid = = 1\n");
  auto zones = load_zones_file(path, nullptr);
  ASSERT_FALSE(zones);
  EXPECT_THAT(zones.error().message, HasSubstr(path + ":2:"));
}

}  // namespace
}  // namespace roboclean::config
