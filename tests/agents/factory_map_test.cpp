#include "agents/factory_map.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace roboclean {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string error_of(std::string_view text) {
  auto map = parse_factory_map(text, "m.map");
  EXPECT_FALSE(map.has_value()) << "expected an error for:\n" << text;
  return map ? "" : map.error().message;
}

TEST(FactoryMap, ParsesHeaderOnOneLineWithSpacesAndComments) {
  auto map = parse_factory_map("# a comment\n3 2 1 100\nB E E\n\nO E E\n", "m.map");
  ASSERT_TRUE(map) << map.error().message;
  EXPECT_EQ(map->grid.width(), 3);
  EXPECT_EQ(map->grid.height(), 2);
  EXPECT_EQ(map->robot_count, 1);
  EXPECT_EQ(map->step_ms, 100);
  EXPECT_EQ(map->grid.at({0, 1}), CellKind::Obstacle);
  ASSERT_EQ(map->grid.bases().size(), 1U);
  EXPECT_EQ(map->grid.bases()[0], (Cell{0, 0}));
}

TEST(FactoryMap, ParsesHeaderOnePerLineAndBasesInRowMajorOrder) {
  auto map = parse_factory_map("3\n2\n2\n50\r\nEEB\r\nBEE\r\n", "m.map");
  ASSERT_TRUE(map) << map.error().message;
  EXPECT_EQ(map->grid.bases()[0], (Cell{2, 0}));
  EXPECT_EQ(map->grid.bases()[1], (Cell{0, 1}));
}

TEST(FactoryMap, RejectsEmptyFile) {
  EXPECT_EQ(error_of(""), "m.map:1:1: empty map file");
  EXPECT_THAT(error_of("# only a comment\n\n"), StartsWith("m.map:1:1: empty map file"));
}

TEST(FactoryMap, RejectsMissingHeader) {
  EXPECT_THAT(error_of("BEE\nEEE\n"), StartsWith("m.map:1:1: missing header"));
  EXPECT_THAT(error_of("3 2 1\nBEE\nEEE\n"), StartsWith("m.map:2:1: missing header"));
  EXPECT_THAT(error_of("3 2\n"), StartsWith("m.map:1:1: missing header"));
}

TEST(FactoryMap, RejectsWrongRowLength) {
  EXPECT_EQ(error_of("3 2 1 0\nBEE\nEE\n"), "m.map:3:3: row 2 has 2 cells, expected 3");
  EXPECT_EQ(error_of("3 2 1 0\nBEEE\nEEE\n"), "m.map:2:4: row 1 is longer than the width 3");
}

TEST(FactoryMap, RejectsUnknownCell) {
  EXPECT_EQ(error_of("3 2 1 0\nBEE\nEXE\n"), "m.map:3:2: unknown cell 'X' (expected E, O or B)");
}

TEST(FactoryMap, RejectsWrongRowCount) {
  EXPECT_EQ(error_of("3 2 1 0\nBEE\n"), "m.map:2:1: expected 2 rows, found 1");
  EXPECT_EQ(error_of("3 1 1 0\nBEE\nEEE\n"), "m.map:3:1: extra row: the header says 1 rows");
}

TEST(FactoryMap, RejectsBaseCountNotRobotCount) {
  EXPECT_EQ(error_of("3 2 2 0\nBEE\nEEE\n"),
            "m.map:1:5: the header says 2 robots but the map has 1 base cells (B)");
}

TEST(FactoryMap, RejectsWalledInBase) {
  EXPECT_EQ(error_of("4 3 2 0\nBEOE\nEOBO\nEEOE\n"),
            "m.map:3:3: the base of robot 2 at (2,1) is walled in: no empty cell is reachable "
            "from it");
}

TEST(FactoryMap, RejectsAbsurdSizesBeforeAllocating) {
  EXPECT_THAT(error_of("1000000 1000000 1 0\nB\n"), HasSubstr("out of range"));
  EXPECT_THAT(error_of("5000 5000 1 0\nB\n"), HasSubstr("larger than the limit"));
  EXPECT_THAT(error_of("0 5 1 0\n"), StartsWith("m.map:1:1: width 0"));
  EXPECT_THAT(error_of("3 2 0 0\nEEE\nEEE\n"), StartsWith("m.map:1:5: robot count 0"));
  EXPECT_THAT(error_of("3 2 99999999999999999999 0\n"), StartsWith("m.map:1:5: missing header"));
}

TEST(FactoryMap, BundledMapsParse) {
  for (const char* name : {"factory.map", "paper-10x10.map"}) {
    std::string path = std::string(ROBOCLEAN_SOURCE_DIR) + "/config/" + name;
    FILE* f = std::fopen(path.c_str(), "rb");
    ASSERT_NE(f, nullptr) << path;
    std::string text;
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;)
      text.append(buf, n);
    std::fclose(f);
    auto map = parse_factory_map(text, path);
    ASSERT_TRUE(map) << map.error().message;
    EXPECT_EQ(map->robot_count, 3);
  }
}

}  // namespace
}  // namespace roboclean
