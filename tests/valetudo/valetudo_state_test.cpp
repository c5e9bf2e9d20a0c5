// Valetudo's attributes and map read into our terms, and located errors for wrong types.
#include "valetudo_client/valetudo_state.hpp"

#include <gtest/gtest.h>

namespace roboclean::valetudo {
namespace {

using nlohmann::json;

json attrs(const std::string& value, const std::string& flag, int level = 71,
           const std::string& battery = "discharging") {
  return json::array({{{"__class", "StatusStateAttribute"}, {"value", value}, {"flag", flag}},
                      {{"__class", "BatteryStateAttribute"}, {"level", level}, {"flag", battery}},
                      {{"__class", "PresetSelectionStateAttribute"}, {"type", "fan_speed"}}});
}

RobotStatus status_of(const json& j) {
  auto a = parse_attributes(j, "robot 1");
  EXPECT_TRUE(a) << a.error().message;
  return a ? to_status(*a) : RobotStatus{};
}

TEST(ValetudoState, EveryStatusMapsToWhatTheAgentsExpect) {
  RobotStatus zone = status_of(attrs("cleaning", "zone"));
  EXPECT_EQ(zone.state, RobotState::Busy);
  EXPECT_TRUE(is_cleaning(zone));
  EXPECT_EQ(zone.charge, 71);
  EXPECT_FALSE(is_cleaning(status_of(attrs("returning", "none"))));
  EXPECT_EQ(status_of(attrs("returning", "none")).action, RobotAction::Docking);
  // Back on the dock to recharge with the job open: still in the run.
  RobotStatus recharge = status_of(attrs("docked", "resumable", 20, "charging"));
  EXPECT_TRUE(is_cleaning(recharge));
  EXPECT_TRUE(recharge.docked);
  EXPECT_TRUE(recharge.charging);
  RobotStatus docked = status_of(attrs("docked", "none", 100, "charged"));
  EXPECT_EQ(docked.state, RobotState::Idle);
  EXPECT_TRUE(docked.docked);
  EXPECT_TRUE(is_serviceable(docked));
  EXPECT_EQ(status_of(attrs("paused", "zone")).state, RobotState::Paused);
  // Someone drives it by hand, or it drives to a go-to target: busy, and not cleaning for us.
  for (const char* v : {"manual_control", "moving"}) {
    RobotStatus s = status_of(attrs(v, "none"));
    EXPECT_EQ(s.state, RobotState::Busy) << v;
    EXPECT_FALSE(is_cleaning(s)) << v;
  }
  json err = attrs("error", "none");
  err[0]["error"] = {{"message", "Wheel stuck"}, {"subsystem", "motors"}};
  RobotStatus e = status_of(err);
  EXPECT_EQ(e.state, RobotState::Error);
  EXPECT_EQ(e.error, "Wheel stuck");
}

TEST(ValetudoState, WrongTypesAreLocatedErrorsNamingTheRobot) {
  json bad = attrs("cleaning", "zone");
  bad[1]["level"] = "full";
  auto a = parse_attributes(bad, "robot 3 (http://10.0.0.3)");
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().code, Errc::Protocol);
  EXPECT_EQ(a.error().message,
            "robot 3 (http://10.0.0.3): field 'attributes[1].level': expected number, got string");
  auto none = parse_attributes(json::array(), "robot 3");
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no StatusStateAttribute"), std::string::npos);
  EXPECT_FALSE(parse_attributes(json::object(), "robot 3"));
  json flag = attrs("cleaning", "zone");
  flag[0]["flag"] = 7;
  EXPECT_FALSE(parse_attributes(flag, "robot 3"));
}

TEST(ValetudoState, TheMapGivesThePoseTheChargerAndTheMapId) {
  json map = {
      {"__class", "ValetudoMap"},
      {"metaData", {{"version", 2}, {"vendorMapId", 853}}},
      {"layers", json::array()},
      {"entities",
       {{{"__class", "PolygonMapEntity"}, {"type", "active_zone"}, {"points", {1, 2, 3}}},
        {{"__class", "PointMapEntity"},
         {"type", "robot_position"},
         {"points", {2562, 2579}},
         {"metaData", {{"angle", 183}}}},
        {{"__class", "PointMapEntity"}, {"type", "charger_location"}, {"points", {2561, 2598}}}}}};
  auto p = parse_map_pose(map, "robot 1");
  ASSERT_TRUE(p) << p.error().message;
  ASSERT_TRUE(p->robot);
  EXPECT_EQ(p->robot->x, 2562);
  EXPECT_EQ(p->robot->y, 2579);
  EXPECT_EQ(p->angle, 183);
  ASSERT_TRUE(p->charger);
  EXPECT_EQ(p->charger->y, 2598);
  EXPECT_EQ(p->map_id, "853");
  map["entities"][1]["points"] = {"x"};
  auto bad = parse_map_pose(map, "robot 1");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("map.entities[1].points"), std::string::npos)
      << bad.error().message;
}

TEST(ValetudoState, OnlyUndismissedDustBinEventsCount) {
  // The shape of ValetudoEvent (backend/lib/valetudo_events): __class, metaData, id, timestamp,
  // processed; newest first.
  json events =
      json::array({{{"__class", "ErrorStateValetudoEvent"},
                    {"id", "e1"},
                    {"processed", false},
                    {"message", "This is an error message"}},
                   {{"__class", "DustBinFullValetudoEvent"},
                    {"metaData", json::object()},
                    {"id", "b2"},
                    {"timestamp", "2026-12-19T06:00:00.000Z"},
                    {"processed", false}},
                   {{"__class", "DustBinFullValetudoEvent"}, {"id", "b1"}, {"processed", true}}});
  auto e = parse_events(events, "robot 1");
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e->bin_full, std::vector<std::string>{"b2"});
  events[1]["processed"] = "no";
  auto bad = parse_events(events, "robot 1");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("events[1].processed"), std::string::npos);
  EXPECT_FALSE(parse_events(json::object(), "robot 1"));
}

TEST(ValetudoState, ZoneCountComesFromThePropertiesAndIsBounded) {
  EXPECT_EQ(parse_zone_count({{"zoneCount", {{"min", 1}, {"max", 5}}}}, "r"), 5);
  EXPECT_EQ(parse_zone_count(json::object(), "r"), 1);
  EXPECT_EQ(parse_zone_count({{"zoneCount", {{"max", 100000}}}}, "r"), 100);
  EXPECT_FALSE(parse_zone_count({{"zoneCount", {{"max", "five"}}}}, "r"));
}

}  // namespace
}  // namespace roboclean::valetudo
