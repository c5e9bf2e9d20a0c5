#include "neato_client/state_parser.hpp"

#include <gtest/gtest.h>

namespace roboclean::neato {
namespace {

using nlohmann::json;

json docked_d7() {
  return json::parse(R"({
    "version": 1, "reqId": "1", "result": "ok", "data": {}, "error": null, "alert": null,
    "state": 1, "action": 0,
    "cleaning": {"category": 2, "mode": 2, "modifier": 1, "navigationMode": 1,
                 "spotWidth": 0, "spotHeight": 0},
    "details": {"isCharging": false, "isDocked": true, "isScheduleEnabled": false,
                "dockHasBeenSeen": false, "charge": 100},
    "availableCommands": {"start": true, "stop": false, "pause": false, "resume": false,
                          "goToBase": false},
    "availableServices": {"findMe": "basic-1", "generalInfo": "basic-1",
                          "houseCleaning": "basic-4", "IECTest": "advanced-1",
                          "manualCleaning": "basic-1", "maps": "basic-2",
                          "preferences": "basic-2", "schedule": "basic-2",
                          "softwareUpdate": "basic-1", "spotCleaning": "basic-3"},
    "meta": {"modelName": "BotVacD7Connected", "firmware": "4.5.3-189"}})");
}

TEST(StateParser, DockedD7) {
  auto s = parse_state(docked_d7(), "OPS1");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->status.state, RobotState::Idle);
  EXPECT_EQ(s->status.action, RobotAction::None);
  EXPECT_EQ(s->status.charge, 100);
  EXPECT_TRUE(s->status.docked);
  EXPECT_FALSE(s->status.charging);
  EXPECT_TRUE(s->status.commands.start);
  EXPECT_FALSE(s->status.commands.go_to_base);
  EXPECT_EQ(s->services.at("houseCleaning"), "basic-4");
  EXPECT_EQ(s->services.at("maps"), "basic-2");
  EXPECT_EQ(s->model, "BotVacD7Connected");
  EXPECT_EQ(s->firmware, "4.5.3-189");
}

TEST(StateParser, ZoneCleanInProgress) {
  json j = docked_d7();
  j["state"] = 2;
  j["action"] = 11;
  j["cleaning"]["category"] = 4;
  j["cleaning"]["mapId"] = "2018-06-26T02:45:10Z";
  j["cleaning"]["boundary"] = {{"id", "b-1"}, {"name", "Hallway"}};
  j["details"]["isDocked"] = false;
  j["details"]["charge"] = 94;
  j["availableCommands"] = {{"stop", true}, {"pause", true}, {"goToBase", true}};
  auto s = parse_state(j, "OPS1");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->status.state, RobotState::Busy);
  EXPECT_EQ(s->status.action, RobotAction::MapCleaning);
  EXPECT_EQ(s->category, 4);
  EXPECT_EQ(s->map_id, "2018-06-26T02:45:10Z");
  EXPECT_EQ(s->boundary_id, "b-1");
  EXPECT_EQ(s->status.charge, 94);
  EXPECT_TRUE(s->status.commands.pause);
  EXPECT_FALSE(s->status.commands.start);  // missing = false
}

TEST(StateParser, ErrorsAlertsAndTheirMeanings) {
  json j = docked_d7();
  j["state"] = 4;
  j["error"] = "ui_error_brush_stuck";
  j["alert"] = "dustbin_full";
  auto s = parse_state(j, "OPS1");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->status.state, RobotState::Error);
  EXPECT_EQ(s->status.error, "ui_error_brush_stuck");
  EXPECT_EQ(s->status.alert, "dustbin_full");
  EXPECT_EQ(describe_code("ui_error_brush_stuck"), "brush stuck or overloaded: clear the brush");
  EXPECT_EQ(describe_code("dustbin_full"), "dust bin full: empty it");
  EXPECT_EQ(describe_code("ui_error_battery_overtemp"),
            "battery fault: check or replace the battery");
  EXPECT_EQ(describe_code("ui_alert_invalid"), "");
  EXPECT_EQ(describe_code("something_new"), "robot reports something_new");
}

TEST(StateParser, UiAlertInvalidMeansNothing) {
  json j = docked_d7();
  j["error"] = "ui_alert_invalid";
  j.erase("alert");
  auto s = parse_state(j, "OPS1");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->status.error, "");
  EXPECT_EQ(s->status.alert, "");
}

TEST(StateParser, UnknownFieldsAndMissingOptionalOnesAreFine) {
  json j = {{"state", 3}, {"brandNewField", {{"x", 1}}}, {"details", {{"charge", 250}}}};
  auto s = parse_state(j, "OPS1");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->status.state, RobotState::Paused);
  EXPECT_EQ(s->status.charge, 100);  // clamped
  EXPECT_TRUE(s->services.empty());
}

TEST(StateParser, OutOfRangeEnumsBecomeInvalid) {
  auto s = parse_state(json{{"state", 9}, {"action", 99}}, "OPS1");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->status.state, RobotState::Invalid);
  EXPECT_EQ(s->status.action, RobotAction::None);
}

TEST(StateParser, WrongTypesAreClearErrors) {
  struct Case {
    json patch;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{{"state", "1"}}, "robot OPS1: field 'state': expected integer, got string"},
      {{{"details", {{"charge", 1.5}}}}, "field 'details.charge': expected integer, got number"},
      {{{"details", {{"isDocked", 1}}}}, "field 'details.isDocked': expected boolean, got integer"},
      {{{"details", "yes"}}, "field 'details': expected object, got string"},
      {{{"availableServices", {{"maps", 2}}}},
       "field 'availableServices.maps': expected string, got integer"},
      {{{"cleaning", {{"boundary", {{"id", 7}}}}}},
       "field 'cleaning.boundary.id': expected string, got integer"},
  };
  for (const auto& c : cases) {
    json j = docked_d7();
    j.merge_patch(c.patch);
    auto s = parse_state(j, "OPS1");
    ASSERT_FALSE(s) << c.patch.dump();
    EXPECT_EQ(s.error().code, Errc::Protocol);
    EXPECT_NE(s.error().message.find(c.message), std::string::npos) << s.error().message;
  }
}

TEST(StateParser, ReplyWithoutStateIsAnError) {
  // The degraded cloud of 2024 answered {version, reqId, result, data} only.
  auto s = parse_state(json{{"version", 1}, {"reqId", "1"}, {"result", "ok"}, {"data", {}}}, "X");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, "robot X: reply carries no robot state");
  EXPECT_FALSE(parse_state(json::array(), "X"));
  EXPECT_FALSE(parse_state(json("text"), "X"));
}

}  // namespace
}  // namespace roboclean::neato
