#include "nir_sensor/link/allergen_detector.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace roboclean::nir {
namespace {

ScanClassification scan(const std::string& material, std::optional<ZoneId> zone, double score = 0.9,
                        int64_t ms = 0) {
  return {"nir-1", RobotId{2}, zone, material, score, TimePoint{Duration{ms}}};
}

TEST(AllergenDetector, HitAfterMConsecutiveScansOnlyOncePerRun) {
  AllergenDetector d({.consecutive = 3});
  EXPECT_FALSE(d.add(scan("peanut_flour", 5, 0.8, 1)));
  EXPECT_FALSE(d.add(scan("peanut_flour", 5, 0.9, 2)));
  auto hit = d.add(scan("peanut_flour", 5, 1.0, 3));
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->material, "peanut_flour");
  EXPECT_EQ(hit->zone, 5);
  EXPECT_EQ(hit->robot, 2);
  EXPECT_EQ(hit->sensor, "nir-1");
  EXPECT_NEAR(hit->score, 0.9, 1e-12);
  EXPECT_EQ(hit->time, TimePoint{Duration{3}});
  for (int i = 0; i < 10; ++i)
    EXPECT_FALSE(d.add(scan("peanut_flour", 5)));  // same run
  EXPECT_FALSE(d.add(scan("dust", 5)));            // the run breaks...
  EXPECT_FALSE(d.add(scan("peanut_flour", 5)));
  EXPECT_FALSE(d.add(scan("peanut_flour", 5)));
  EXPECT_TRUE(d.add(scan("peanut_flour", 5)));  // ...so a new run can hit again
}

TEST(AllergenDetector, NegativesLowScoresAndChangesResetTheCount) {
  AllergenDetector d({.consecutive = 2, .min_score = 0.5});
  EXPECT_FALSE(d.add(scan("peanut_flour", 5)));
  EXPECT_FALSE(d.add(scan("peanut_flour", 5, 0.4)));  // below min_score: negative
  EXPECT_FALSE(d.add(scan("peanut_flour", 5)));
  EXPECT_FALSE(d.add(scan("wheat_flour", 5)));   // another material restarts the run
  EXPECT_FALSE(d.add(scan("peanut_flour", 6)));  // another zone restarts the run
  auto hit = d.add(scan("peanut_flour", 6));
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->zone, 6);
  EXPECT_FALSE(d.add(scan("unknown", 6)));
}

TEST(AllergenDetector, SensorsAreIndependent) {
  AllergenDetector d({.consecutive = 2});
  auto other = scan("peanut_flour", 5);
  other.sensor = "nir-2";
  EXPECT_FALSE(d.add(scan("peanut_flour", 5)));
  EXPECT_FALSE(d.add(other));
  EXPECT_TRUE(d.add(scan("peanut_flour", 5)));
  EXPECT_TRUE(d.add(other));
}

TEST(AllergenLog, AppendsJsonLines) {
  auto path = (std::filesystem::temp_directory_path() / "nirlink_allergens.jsonl").string();
  std::filesystem::remove(path);
  {
    auto log = AllergenLog::open(path);
    ASSERT_TRUE(log) << log.error().message;
    AllergenHit a{"nir-1", 2, 5, "peanut_flour", 0.93, TimePoint{std::chrono::hours(24)}, 3};
    AllergenHit b{"fixed-7", std::nullopt, std::nullopt, "wheat_flour", 0.7, {}, 4};
    ASSERT_TRUE(log->append(a));
    ASSERT_TRUE(log->append(b));
  }
  auto log = AllergenLog::open(path);  // reopening appends
  ASSERT_TRUE(log->append({"nir-1", 1, 1, "peanut_flour", 1.0, {}, 3}));
  std::ifstream in(path);
  std::string line;
  std::vector<nlohmann::json> rows;
  while (std::getline(in, line))
    rows.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0]["time"], "1970-01-02T00:00:00Z");
  EXPECT_EQ(rows[0]["zone"], 5);
  EXPECT_EQ(rows[0]["robot"], 2);
  EXPECT_EQ(rows[0]["material"], "peanut_flour");
  EXPECT_DOUBLE_EQ(rows[0]["score"].get<double>(), 0.93);
  EXPECT_TRUE(rows[1]["robot"].is_null());
  EXPECT_TRUE(rows[1]["zone"].is_null());
  std::filesystem::remove(path);
}

TEST(AllergenLog, UnwritablePathIsAnError) {
  auto log = AllergenLog::open("/nonexistent-dir/allergens.jsonl");
  ASSERT_FALSE(log);
  EXPECT_NE(log.error().message.find("/nonexistent-dir/allergens.jsonl"), std::string::npos);
}

}  // namespace
}  // namespace roboclean::nir
