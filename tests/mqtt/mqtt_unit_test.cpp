// The MQTT pieces that need no broker: the outbox's bounds, the broker URL, what an incoming
// message asks for, and every discovery config against Home Assistant's schema.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "daemon/mqtt/discovery.hpp"
#include "daemon/mqtt/inbound.hpp"
#include "mqtt_client/link_options.hpp"
#include "mqtt_client/outbox.hpp"
#include "tests/mqtt/ha_schema.hpp"

using roboclean::testing::ha_schema_problems;

namespace {

using namespace roboclean;
using namespace roboclean::mqtt;
using namespace roboclean::mqtt_bridge;
using nlohmann::json;
using ::testing::HasSubstr;

OutMessage state(std::string topic, std::string payload) {
  return {std::move(topic), std::move(payload), Delivery::State, true, {}};
}
OutMessage event(std::string topic, std::string payload) {
  return {std::move(topic), std::move(payload), Delivery::Event, false, {}};
}

TEST(Outbox, ANewerStateReplacesTheOneWaitingForItsTopic) {
  Outbox box(10);
  box.push(state("a", "1"));
  box.push(event("e", "x"));
  box.push(state("a", "2"));
  EXPECT_EQ(box.size(), 2u);
  EXPECT_EQ(box.take()->payload, "2");  // in the older one's place, before the event
  EXPECT_EQ(box.take()->payload, "x");
  EXPECT_FALSE(box.take());
}

TEST(Outbox, AFullOutboxDropsTheOldestStateFirstAndAnEventOnlyWhenNothingElseIsLeft) {
  Outbox box(3);
  box.push(event("e", "1"));
  box.push(state("a", "1"));
  box.push(state("b", "1"));
  EXPECT_FALSE(box.push(event("e", "2")));  // "a" made room
  EXPECT_EQ(box.dropped_state(), 1u);
  EXPECT_FALSE(box.push(event("e", "3")));   // "b"
  auto dropped = box.push(event("e", "4"));  // only events left: the oldest goes, counted
  ASSERT_TRUE(dropped);
  EXPECT_EQ(dropped->payload, "1");
  EXPECT_EQ(box.dropped_events(), 1u);
  EXPECT_EQ(box.size(), 3u);
}

TEST(Outbox, TenMinutesOfAThousandRobotsWithTheBrokerAwayStayWithinTheCap) {
  // Each robot's state once a second for 600 s, and a task event every second: the waiting
  // state values stay one per topic, and no event is lost while there is room.
  Outbox box(2'000);
  for (int second = 0; second < 600; ++second) {
    for (int robot = 0; robot < 1000; ++robot)
      box.push(state("r/" + std::to_string(robot), std::to_string(second)));
    box.push(event("t", std::to_string(second)));
    ASSERT_LE(box.size(), 2'000u);
  }
  EXPECT_EQ(box.dropped_events(), 0u) << "1000 state topics + 600 events fit in 2000";
  EXPECT_EQ(box.size(), 1'600u);
  EXPECT_EQ(box.take()->payload, "599");  // robot 0's latest
}

TEST(Outbox, UnacknowledgedMessagesAreSentAgainAfterTheConnectionIsLost) {
  Outbox box(10);
  box.push(event("e", "1"));
  box.push(state("a", "1"));
  box.sent(7, *box.take());
  box.sent(8, *box.take());
  box.push(state("a", "2"));  // newer than the one in flight
  EXPECT_TRUE(box.acknowledged(7));
  EXPECT_FALSE(box.acknowledged(99));
  box.connection_lost();
  EXPECT_EQ(box.in_flight(), 0u);
  EXPECT_EQ(box.take()->payload, "2");  // the in-flight "1" of "a" is not sent again
  EXPECT_FALSE(box.take());
}

TEST(BrokerUrl, ParsesHostsPortsAndSchemesAndNamesWhatIsWrong) {
  EXPECT_EQ(*parse_broker_url("mqtt://127.0.0.1"), (BrokerAddress{"127.0.0.1", 1883, false}));
  EXPECT_EQ(*parse_broker_url("mqtts://broker.plant:9883/"),
            (BrokerAddress{"broker.plant", 9883, true}));
  EXPECT_EQ(*parse_broker_url("mqtts://[::1]"), (BrokerAddress{"::1", 8883, true}));
  EXPECT_THAT(parse_broker_url("http://x").error().message, HasSubstr("mqtt://"));
  EXPECT_THAT(parse_broker_url("mqtt://x:0").error().message, HasSubstr("port"));
  EXPECT_THAT(parse_broker_url("mqtt://x:99999").error().message, HasSubstr("port"));
  EXPECT_THAT(parse_broker_url("mqtt://:1883").error().message, HasSubstr("no host"));
  EXPECT_THAT(parse_broker_url("mqtt://u@x").error().message, HasSubstr("host"));
  EXPECT_THAT(parse_broker_url("mqtt://[::1").error().message, HasSubstr("["));
}

const Topics kTopics{"roboclean/v1", "homeassistant", "plant"};

InMessage in(std::string topic, std::string payload) {
  InMessage m;
  m.topic = std::move(topic);
  m.payload = std::move(payload);
  return m;
}

TEST(Inbound, HomeAssistantsVacuumCommandsBecomeTheApisRobotCommands) {
  auto pause = parse_inbound(kTopics, in("roboclean/v1/robots/2/ha/command", "pause"));
  EXPECT_EQ(pause.kind, Inbound::Kind::RobotCommand);
  EXPECT_EQ(pause.id, 2);
  EXPECT_EQ(json::parse(pause.body), json({{"command", "pause"}}));
  EXPECT_EQ(pause.client, "mqtt:homeassistant");
  EXPECT_EQ(
      json::parse(parse_inbound(kTopics, in("roboclean/v1/robots/2/ha/command", "return_to_base"))
                      .body)["command"],
      "send_to_base");
  EXPECT_EQ(parse_inbound(kTopics, in("roboclean/v1/robots/2/ha/command", "start")).kind,
            Inbound::Kind::RobotStart);
  auto bad = parse_inbound(kTopics, in("roboclean/v1/robots/2/ha/command", "dance\x01"));
  EXPECT_EQ(bad.kind, Inbound::Kind::Invalid);
  EXPECT_THAT(bad.error, HasSubstr("\\x01"));
}

TEST(Inbound, SendCommandCleansAZoneWithThatRobot) {
  auto a = parse_inbound(kTopics, in("roboclean/v1/robots/3/ha/send_command",
                                     R"({"command": "clean_zone", "zone": "Oven hall"})"));
  EXPECT_EQ(a.kind, Inbound::Kind::TaskRequest);
  EXPECT_EQ(json::parse(a.body), json({{"zone", "Oven hall"}, {"robot", 3}}));
  auto b = parse_inbound(kTopics, in("roboclean/v1/robots/3/ha/send_command", "clean_zone 4"));
  EXPECT_EQ(json::parse(b.body), json({{"zone", 4}, {"robot", 3}}));
  EXPECT_EQ(parse_inbound(kTopics, in("roboclean/v1/robots/3/ha/send_command", "dance")).kind,
            Inbound::Kind::Invalid);
}

TEST(Inbound, RequestsKeepTheirReplyTopicAndRefuseOnesThatPointAtOurTree) {
  auto m = in("roboclean/v1/tasks/request", R"({"zone": 2, "reply_to": "plant/replies/7"})");
  auto a = parse_inbound(kTopics, m);
  EXPECT_EQ(a.kind, Inbound::Kind::TaskRequest);
  EXPECT_EQ(a.reply_to, "plant/replies/7");
  EXPECT_EQ(json::parse(a.body), json({{"zone", 2}}));  // reply_to is ours, not the API's
  for (const char* topic : {"homeassistant/vacuum/x/config", "roboclean/v1/robots/1/ha/state",
                            "a/+/b", "#", "$SYS/x"}) {
    auto r = parse_inbound(
        kTopics, in("roboclean/v1/tasks/request", json({{"zone", 2}, {"reply_to", topic}}).dump()));
    EXPECT_EQ(r.kind, Inbound::Kind::Invalid) << topic;
  }
  auto ok = in("roboclean/v1/tasks/request", "{}");
  ok.response_topic = "roboclean/v1/replies/scada";
  ok.correlation = "c1";
  auto b = parse_inbound(kTopics, ok);
  EXPECT_EQ(b.reply_to, "roboclean/v1/replies/scada");
  EXPECT_EQ(b.correlation, "c1");
}

TEST(Inbound, MalformedRetainedForeignAndEchoedMessagesAskForNothing) {
  using K = Inbound::Kind;
  EXPECT_EQ(parse_inbound(kTopics, in("roboclean/v1/tasks/request", "{nope")).kind, K::Invalid);
  EXPECT_EQ(parse_inbound(kTopics, in("roboclean/v1/tasks/request", "[1]")).kind, K::Invalid);
  EXPECT_EQ(parse_inbound(kTopics, in("roboclean/v1/tasks/request", "\xff")).kind, K::Invalid);
  EXPECT_EQ(
      parse_inbound(kTopics, in("roboclean/v1/tasks/request", std::string(kMaxPayload + 1, ' ')))
          .kind,
      K::Invalid);
  EXPECT_EQ(parse_inbound(kTopics, in("roboclean/v1/robots/x/command", "{}")).kind, K::Invalid);
  EXPECT_EQ(parse_inbound(kTopics, in("roboclean/v1/robots/1/state", "{}")).kind, K::Ignore);
  EXPECT_EQ(parse_inbound(kTopics, in("elsewhere/robots/1/command", "{}")).kind, K::Ignore);
  auto retained = in("roboclean/v1/robots/1/ha/command", "stop");
  retained.retained = true;  // a command must not run again at every subscribe
  EXPECT_EQ(parse_inbound(kTopics, retained).kind, K::Ignore);
  auto config = in("homeassistant/button/roboclean_plant_zone_9_clean/config", "{}");
  config.retained = true;
  auto c = parse_inbound(kTopics, config);
  EXPECT_EQ(c.kind, K::RetainedConfig);
  EXPECT_EQ(c.object_id, "roboclean_plant_zone_9_clean");
  config.topic = "homeassistant/button/someone_else/config";
  EXPECT_EQ(parse_inbound(kTopics, config).kind, K::Ignore);
  EXPECT_EQ(parse_inbound(kTopics, in("homeassistant/status", "online")).online, true);
}

RobotView robot(RobotId id, RobotState state, RobotAction action, bool docked) {
  RobotView v;
  v.id = id;
  v.name = "Robot " + std::to_string(id);
  v.online = true;
  RobotStatus s;
  s.state = state;
  s.action = action;
  s.docked = docked;
  v.status = s;
  return v;
}

TEST(Discovery, RobotStatesAreOnlyHomeAssistantsVacuumStates) {
  EXPECT_STREQ(ha_vacuum_state(robot(1, RobotState::Busy, RobotAction::HouseCleaning, false)),
               "cleaning");
  EXPECT_STREQ(ha_vacuum_state(robot(1, RobotState::Busy, RobotAction::Docking, false)),
               "returning");
  EXPECT_STREQ(ha_vacuum_state(robot(1, RobotState::Idle, RobotAction::None, true)), "docked");
  EXPECT_STREQ(ha_vacuum_state(robot(1, RobotState::Idle, RobotAction::None, false)), "idle");
  EXPECT_STREQ(ha_vacuum_state(robot(1, RobotState::Paused, RobotAction::None, false)), "paused");
  EXPECT_STREQ(ha_vacuum_state(robot(1, RobotState::Error, RobotAction::None, false)), "error");
  RobotView lost = robot(1, RobotState::Busy, RobotAction::HouseCleaning, false);
  lost.online = false;
  EXPECT_STREQ(ha_vacuum_state(lost), "error");
}

TEST(Discovery, EveryConfigFollowsHomeAssistantsSchemaForItsPlatform) {
  std::vector<Zone> zones(2);
  zones[0].id = 1;
  zones[0].name = "Oven hall";
  zones[1].id = 8;
  zones[1].name = "Sieve corner";
  std::vector<EntityConfig> all = fleet_entities(kTopics, "1.2.3", zones);
  for (auto& e : robot_entities(kTopics, "1.2.3", robot(4, RobotState::Idle, RobotAction::None, 1)))
    all.push_back(e);
  for (auto& e : sensor_entities(kTopics, "1.2.3", {"nir/robot 1", std::nullopt, RobotId(1)}))
    all.push_back(e);
  EXPECT_EQ(all.size(), 3u + 2u + 3u + 3u);
  std::set<std::string> ids;
  for (const EntityConfig& e : all) {
    SCOPED_TRACE(e.unique_id);
    EXPECT_EQ(ha_schema_problems(e.component, e.topic(kTopics), e.config, "homeassistant",
                                 "roboclean_plant_"),
              std::vector<std::string>{});
    EXPECT_TRUE(ids.insert(e.unique_id).second) << "unique ids are unique";
  }
  // A name with a slash and a space stays one topic level.
  EXPECT_EQ(all.back().topic(kTopics),
            "homeassistant/event/roboclean_plant_sensor_nir_robot_1_hit/config");
}

TEST(Discovery, TheSchemaCheckCatchesWhatHomeAssistantWouldRefuse) {
  json vacuum =
      robot_entities(kTopics, "1", robot(4, RobotState::Idle, RobotAction::None, 1))[0].config;
  const std::string topic = "homeassistant/vacuum/roboclean_plant_robot_4_vacuum/config";
  EXPECT_TRUE(
      ha_schema_problems("vacuum", topic, vacuum, "homeassistant", "roboclean_plant_").empty());
  json wild = vacuum;
  wild["state_topic"] = "roboclean/v1/robots/+/ha/state";
  EXPECT_FALSE(
      ha_schema_problems("vacuum", topic, wild, "homeassistant", "roboclean_plant_").empty());
  json unknown_feature = vacuum;
  unknown_feature["supported_features"].push_back("fly");
  EXPECT_FALSE(
      ha_schema_problems("vacuum", topic, unknown_feature, "homeassistant", "roboclean_plant_")
          .empty());
  json no_origin = vacuum;
  no_origin.erase("origin");
  EXPECT_FALSE(
      ha_schema_problems("vacuum", topic, no_origin, "homeassistant", "roboclean_plant_").empty());
  EXPECT_FALSE(ha_schema_problems("vacuum", "homeassistant/vacuum/other/config", vacuum,
                                  "homeassistant", "roboclean_plant_")
                   .empty());
}

}  // namespace
