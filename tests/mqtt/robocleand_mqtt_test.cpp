// The real robocleand against Debian's real mosquitto: TLS with a test CA, a password file, an
// ACL. Home Assistant is played by a plain libmosquitto client with HA's own rights.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/mqtt/ha_schema.hpp"
#include "tests/support/daemon_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/mosquitto_broker.hpp"
#include "tests/support/mqtt_test_client.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace roboclean::testing;
using namespace std::chrono_literals;

constexpr char kDaemonPassword[] = "rc-Secret-4711";

// The ACL we ship (config/mosquitto/roboclean.acl), so that what we tell plants to use is what
// these tests run against.
std::string shipped_acl() {
  std::ifstream in(source_path("config/mosquitto/roboclean.acl"));
  return std::string(std::istreambuf_iterator<char>(in), {});
}

json parse(const std::string& s) {
  return json::parse(s, nullptr, false);
}

class RobocleandMqtt : public ::testing::Test {
 protected:
  RobocleandMqtt()
      : broker_(dir_,
                {{"roboclean", kDaemonPassword},
                 {"homeassistant", "ha-pw"},
                 {"scada", "scada-pw"},
                 {"display", "display-pw"}},
                shipped_acl()) {}

  void SetUp() override { broker_.start(); }

  std::string config(const std::string& extra_zones = "", const std::string& step = "10ms") const {
    std::string model = source_path("config/nir/allergen-model.json");
    return "config_version = 1\n"
           "[backend.simulator]\nmap = \"" +
           source_path("config/factory.map") + "\"\nstep_period = \"" + step +
           "\"\n"
           "[[backend.simulator.spills]]\nmaterial = \"peanut_flour\"\nrect = [4, 4, 8, 8]\n"
           "[factory]\nzones_file = \"" +
           source_path("config/factory.zones.toml") +
           "\"\n[[zones]]\nid = 60\nname = \"Mixer apron\"\nrect = [4, 4, 8, 8]\n" + extra_zones +
           "[[sensors]]\nid = \"nir-r1\"\ntransport = \"emulated\"\nrobot = 1\nmodel = \"" + model +
           "\"\nemulator_library = \"" + source_path("config/nir") +
           "\"\nscan_interval = \"15ms\"\npriority = 0\ndeadline = \"10m\"\n"
           "[fleet]\npoll_interval = \"100ms\"\n"
           "[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
           (dir_ / "api.sock") + "\"\n[paths]\nstate_dir = \"" + (dir_ / "state") +
           "\"\nlogs_dir = \"" + (dir_ / "logs") +
           "\"\n"
           "[mqtt]\nbroker = \"mqtts://127.0.0.1:" +
           std::to_string(broker_.tls_port()) + "\"\nca_file = \"" + broker_.ca_file() +
           "\"\nusername = \"roboclean\"\npassword_file = \"" +
           dir_.write("mqtt-password", kDaemonPassword, 0600) + "\"\nclient_id = \"plant\"\n" +
           "keepalive = \"5s\"\n";
  }
  void start_daemon(const std::string& extra_zones = "", const std::string& step = "10ms") {
    daemon_.reset();  // its notify socket has the same path as the next one's
    daemon_ = std::make_unique<DaemonProcess>(
        dir_.write("roboclean.toml", config(extra_zones, step)), dir_.path());
    ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  }
  std::unique_ptr<MqttTestClient> client(const std::string& user, const std::string& password,
                                         const std::string& id, bool clean = true) {
    auto c = std::make_unique<MqttTestClient>(id, user, password, broker_.plain_port(), clean);
    EXPECT_TRUE(c->connect()) << user << " connack " << c->connack();
    return c;
  }
  json api_get(const std::string& path) {
    auto r = unix_client(dir_ / "api.sock")->Get(path);
    if (!r || r->status != 200) return {};
    return parse(r->body);
  }
  json api_post(const std::string& path, const json& body) {
    httplib::Headers auth{{"Authorization", "Bearer " + api_token(dir_ / "state")}};
    auto r = unix_client(dir_ / "api.sock")->Post(path, auth, body.dump(), "application/json");
    if (!r) return {};
    return parse(r->body);
  }
  // The robot whose HA state becomes @p state, by the vacuum state topics.
  std::optional<int> robot_in(MqttTestClient& ha, const std::string& state,
                              std::chrono::milliseconds timeout = 20s) {
    std::optional<int> robot;
    eventually(
        [&] {
          for (const auto& m : ha.messages()) {
            if (m.topic.ends_with("/ha/state") && parse(m.payload)["state"] == state) {
              robot = std::stoi(m.topic.substr(std::string("roboclean/v1/robots/").size()));
            }
          }
          return robot.has_value();
        },
        timeout);
    return robot;
  }
  std::string last_payload(MqttTestClient& c, const std::string& topic) {
    std::string last = "<none>";
    for (const auto& m : c.messages())
      if (m.topic == topic) last = m.payload;
    return last;
  }

  TempDir dir_;
  MosquittoBroker broker_;
  std::unique_ptr<DaemonProcess> daemon_;
};

TEST_F(RobocleandMqtt, EveryRobotSensorAndZoneAppearsInHomeAssistantsDiscovery) {
  start_daemon();
  auto ha = client("homeassistant", "ha-pw", "ha");
  ha->subscribe("homeassistant/#");
  ha->subscribe("roboclean/v1/#");
  // 3 fleet counters + 8 zones from the file + zone 60; 3 robots x 3; 1 sensor x 3.
  const size_t expected = 3 + 9 + 9 + 3;
  auto configs = [&] {
    std::map<std::string, ReceivedMessage> by_topic;
    for (const auto& m : ha->messages())
      if (m.topic.ends_with("/config")) by_topic[m.topic] = m;
    return by_topic;
  };
  ASSERT_TRUE(eventually([&] { return configs().size() >= expected; }, 15s))
      << configs().size() << " configs\n"
      << daemon_->output();
  std::set<std::string> platforms;
  for (const auto& [topic, m] : configs()) {
    SCOPED_TRACE(topic);
    json c = parse(m.payload);
    std::string component = topic.substr(14, topic.find('/', 14) - 14);
    platforms.insert(component);
    EXPECT_EQ(ha_schema_problems(component, topic, c, "homeassistant", "roboclean_plant_"),
              std::vector<std::string>{});
    EXPECT_EQ(c["availability"][0]["topic"], "roboclean/v1/availability");
  }
  EXPECT_EQ(configs().size(), expected);
  EXPECT_EQ(platforms,
            (std::set<std::string>{"binary_sensor", "button", "event", "sensor", "vacuum"}));
  // Retained: a client that subscribes now gets every config and the availability at once.
  auto late = client("homeassistant", "ha-pw", "ha-late");
  late->subscribe("homeassistant/+/+/config");
  late->subscribe("roboclean/v1/availability");
  ASSERT_TRUE(eventually([&] { return late->messages().size() >= expected + 1; }, 5s));
  for (const auto& m : late->messages())
    EXPECT_TRUE(m.retained) << m.topic;
  EXPECT_EQ(last_payload(*late, "roboclean/v1/availability"), "online");
  // Every robot's state is one of HA's, and its battery is a number.
  for (int robot = 1; robot <= 3; ++robot) {
    auto s = ha->wait_for(
        "roboclean/v1/robots/" + std::to_string(robot) + "/state",
        [](const ReceivedMessage& m) { return parse(m.payload)["battery"].is_number(); });
    ASSERT_TRUE(s) << robot;
    EXPECT_THAT(std::string(parse(s->payload)["ha_state"]),
                ::testing::AnyOf("cleaning", "docked", "paused", "idle", "returning", "error"));
  }
  json status = api_get("/api/v1/status");
  EXPECT_EQ(status["mqtt"]["connected"], true) << status.dump();
  EXPECT_THAT(daemon_->output(), Not(HasSubstr(kDaemonPassword)));
  EXPECT_THAT(broker_.log(), Not(HasSubstr(kDaemonPassword)));
}

TEST_F(RobocleandMqtt, HomeAssistantPausesACleaningRobotAndAClientWithoutRightsCannot) {
  start_daemon();
  auto ha = client("homeassistant", "ha-pw", "ha");
  ha->subscribe("roboclean/v1/robots/+/ha/state");
  // Oven hall: big enough that the robot is still cleaning when the commands come.
  ASSERT_TRUE(api_post("/api/v1/tasks", {{"zone", 1}, {"priority", 1}}).contains("id"));
  auto robot = robot_in(*ha, "cleaning");
  ASSERT_TRUE(robot) << daemon_->output();
  const std::string state_topic = "roboclean/v1/robots/" + std::to_string(*robot) + "/ha/state";
  const std::string command_topic = "roboclean/v1/robots/" + std::to_string(*robot) + "/ha/command";

  auto display = client("display", "display-pw", "display");
  display->publish(command_topic, "stop");  // may only read: the broker's ACL drops it
  std::this_thread::sleep_for(scaled(1500ms));
  EXPECT_EQ(parse(last_payload(*ha, state_topic))["state"], "cleaning");
  EXPECT_THAT(daemon_->output(), Not(HasSubstr("stop by")));

  ha->publish(command_topic, "pause");
  EXPECT_TRUE(ha->wait_for(state_topic, [](const ReceivedMessage& m) {
    return parse(m.payload)["state"] == "paused";
  })) << daemon_->output();
  EXPECT_THAT(daemon_->output(), HasSubstr("pause by mqtt:homeassistant"));
  ha->clear();
  ha->publish(command_topic, "start");  // resumes the paused run
  EXPECT_TRUE(ha->wait_for(state_topic, [](const ReceivedMessage& m) {
    return parse(m.payload)["state"] == "cleaning";
  })) << daemon_->output();
  EXPECT_THAT(daemon_->output(), HasSubstr("resume by mqtt:homeassistant"));
}

TEST_F(RobocleandMqtt, AZoneButtonMakesATaskAndARequestIsAnsweredOnItsResponseTopic) {
  start_daemon();
  auto ha = client("homeassistant", "ha-pw", "ha");
  ha->subscribe("roboclean/v1/tasks/events");
  ASSERT_TRUE(
      eventually([&] { return api_get("/api/v1/status")["mqtt"]["connected"] == true; }, 10s));
  std::this_thread::sleep_for(scaled(300ms));  // robocleand's subscriptions are in place
  ha->publish("roboclean/v1/zones/8/clean", "PRESS");
  auto made = ha->wait_for("roboclean/v1/tasks/events", [](const ReceivedMessage& m) {
    return parse(m.payload)["task"]["zone"] == 8;
  });
  ASSERT_TRUE(made) << daemon_->output();
  json task = parse(made->payload)["task"];
  EXPECT_EQ(api_get("/api/v1/tasks/" + std::to_string(task["id"].get<int>()))["zone"], 8);

  auto scada = client("scada", "scada-pw", "scada");
  scada->subscribe("replies/scada/#");
  std::this_thread::sleep_for(scaled(200ms));
  scada->publish("roboclean/v1/tasks/request", R"({"zone": "Line 2", "priority": 1})", false,
                 "replies/scada/1", "req-1");
  auto reply = scada->wait_for("replies/scada/1",
                               [](const ReceivedMessage& m) { return m.correlation == "req-1"; });
  ASSERT_TRUE(reply) << daemon_->output();
  EXPECT_EQ(parse(reply->payload)["status"], 201) << reply->payload;
  EXPECT_EQ(parse(reply->payload)["body"]["zone"], 2);

  scada->publish("roboclean/v1/tasks/request", "{nope", false, "replies/scada/1", "req-2");
  auto refused = scada->wait_for("replies/scada/1",
                                 [](const ReceivedMessage& m) { return m.correlation == "req-2"; });
  ASSERT_TRUE(refused);
  EXPECT_EQ(parse(refused->payload)["status"], 400);
  scada->publish("roboclean/v1/tasks/request",
                 R"({"zone": 999, "reply_to": "replies/scada/json"})");
  auto unknown = scada->wait_for("replies/scada/json", [](const ReceivedMessage&) { return true; });
  ASSERT_TRUE(unknown) << "a 3.1.1 client names its reply topic in the payload";
  EXPECT_EQ(parse(unknown->payload)["status"], 404);
  EXPECT_EQ(api_get("/api/v1/status")["service"], "robocleand") << "still serving";
}

TEST_F(RobocleandMqtt, AnAllergenHitTurnsTheSensorOnAndItsAcknowledgementTurnsItOff) {
  start_daemon();
  auto ha = client("homeassistant", "ha-pw", "ha");
  ha->subscribe("roboclean/v1/#");
  ASSERT_TRUE(
      eventually([&] { return api_get("/api/v1/status")["mqtt"]["connected"] == true; }, 10s));
  ASSERT_TRUE(api_post("/api/v1/tasks", {{"zone", 60}, {"priority", 1}}).contains("id"));
  auto hit = ha->wait_for(
      "roboclean/v1/sensors/nir-r1/event",
      [](const ReceivedMessage& m) {
        return parse(m.payload)["event_type"] == "allergen_detected";
      },
      60s);
  ASSERT_TRUE(hit) << daemon_->output();
  json event = parse(hit->payload);
  EXPECT_EQ(event["allergen"], "peanut_flour");
  EXPECT_FALSE(hit->retained) << "an event is not retained: HA would replay it";
  auto on = ha->wait_for("roboclean/v1/sensors/nir-r1/state", [](const ReceivedMessage& m) {
    return parse(m.payload)["allergen"] == true;
  });
  ASSERT_TRUE(on);
  auto alert = ha->wait_for("roboclean/v1/alerts/events", [](const ReceivedMessage& m) {
    return parse(m.payload)["event"] == "allergen_detected";
  });
  ASSERT_TRUE(alert);
  EXPECT_TRUE(parse(alert->payload)["spectrum"].is_object()) << "the evidence goes with it";

  int id = event["alert"].get<int>();
  EXPECT_EQ(api_post("/api/v1/alerts/" + std::to_string(id) + "/ack",
                     {{"note", "swept"}})["acknowledged"],
            id);
  EXPECT_TRUE(ha->wait_for("roboclean/v1/sensors/nir-r1/state", [](const ReceivedMessage& m) {
    return parse(m.payload)["allergen"] == false;
  })) << daemon_->output();
  EXPECT_TRUE(ha->wait_for("roboclean/v1/sensors/nir-r1/event", [](const ReceivedMessage& m) {
    return parse(m.payload)["event_type"] == "allergen_acknowledged";
  }));
}

TEST_F(RobocleandMqtt, HomeAssistantsBirthBringsTheConfigsAgain) {
  start_daemon();
  auto ha = client("homeassistant", "ha-pw", "ha");
  ha->subscribe("homeassistant/+/+/config");
  auto live = [](const ReceivedMessage& m) { return !m.retained && !m.payload.empty(); };
  ASSERT_TRUE(eventually([&] { return ha->messages().size() >= 24; }, 15s));
  std::this_thread::sleep_for(scaled(500ms));  // the first round has arrived
  size_t before = ha->count(live);
  ha->publish("homeassistant/status", "online");
  EXPECT_TRUE(eventually([&] { return ha->count(live) >= before + 24; }, 10s))
      << ha->count(live) - before << " configs again\n"
      << daemon_->output();
}

TEST_F(RobocleandMqtt, AKilledDaemonTurnsOfflineWithinTheKeepalive) {
  start_daemon();
  auto ha = client("homeassistant", "ha-pw", "ha");
  ha->subscribe("roboclean/v1/availability");
  ASSERT_TRUE(ha->wait_for("roboclean/v1/availability",
                           [](const ReceivedMessage& m) { return m.payload == "online"; }));
  auto killed = std::chrono::steady_clock::now();
  daemon_->kill(SIGKILL);
  // The broker sends the will after 1.5 keep-alives (5 s) without a packet.
  ASSERT_TRUE(ha->wait_for(
      "roboclean/v1/availability", [](const ReceivedMessage& m) { return m.payload == "offline"; },
      12s));
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_LT(seconds, 1.5 * 5 + 2) << "within 1.5 x keepalive";
  RecordProperty("offline_after_s", std::to_string(seconds));
}

TEST_F(RobocleandMqtt, ACleanStopSaysOfflineItself) {
  start_daemon();
  auto ha = client("homeassistant", "ha-pw", "ha");
  ha->subscribe("roboclean/v1/availability");
  ASSERT_TRUE(ha->wait_for("roboclean/v1/availability",
                           [](const ReceivedMessage& m) { return m.payload == "online"; }));
  daemon_->kill(SIGTERM);
  EXPECT_EQ(daemon_->wait(), 0) << daemon_->output();
  EXPECT_TRUE(ha->wait_for(
      "roboclean/v1/availability", [](const ReceivedMessage& m) { return m.payload == "offline"; },
      2s));
}

TEST_F(RobocleandMqtt, TheBrokerGoesAwayAndComesBackAndNoTaskEventIsLost) {
  start_daemon("", "2ms");  // 50x the factory's pace: 12 s are ten minutes of factory time
  {
    // A persistent session, so that what robocleand sends after the restart waits for it.
    auto scada = client("scada", "scada-pw", "scada", false);
    scada->subscribe("roboclean/v1/tasks/events");
    std::this_thread::sleep_for(scaled(500ms));
  }
  ASSERT_TRUE(
      eventually([&] { return api_get("/api/v1/status")["mqtt"]["connected"] == true; }, 10s));
  broker_.stop(SIGTERM);
  ASSERT_TRUE(
      eventually([&] { return api_get("/api/v1/status")["mqtt"]["connected"] == false; }, 10s));
  std::vector<int> made;
  for (int zone : {2, 3, 8}) {
    json t = api_post("/api/v1/tasks", {{"zone", zone}, {"note", "during the outage"}});
    ASSERT_TRUE(t.contains("id")) << t.dump();
    made.push_back(t["id"].get<int>());
  }
  // Robots move and tasks change while the broker is away for ten minutes of factory time:
  // what waits stays small, one value per state topic, and memory stays flat.
  auto rss_kib = [&] {
    std::ifstream in("/proc/" + std::to_string(daemon_->pid()) + "/status");
    std::string line;
    while (std::getline(in, line))
      if (line.starts_with("VmRSS:")) return std::stol(line.substr(6));
    return 0L;
  };
  long rss_before = rss_kib();
  int64_t most = 0;
  for (int i = 0; i < 12; ++i) {
    std::this_thread::sleep_for(1s);  // not scaled: factory time, not a wait for the code
    json queued = api_get("/api/v1/status")["mqtt"]["queued"];
    if (queued.is_number()) most = std::max(most, queued.get<int64_t>());
  }
  RecordProperty("rss_growth_kib", std::to_string(rss_kib() - rss_before));
  EXPECT_GT(most, 0);
  EXPECT_LT(most, 300) << "coalesced: robots x topics + fleet + events";
  broker_.start();
  auto scada = client("scada", "scada-pw", "scada", false);
  for (int id : made) {
    EXPECT_TRUE(scada->wait_for(
        "roboclean/v1/tasks/events",
        [id](const ReceivedMessage& m) { return parse(m.payload)["task"]["id"] == id; }, 20s))
        << "task " << id << "\n"
        << daemon_->output();
  }
  json mqtt;
  ASSERT_TRUE(
      eventually([&] { return (mqtt = api_get("/api/v1/status")["mqtt"]).is_object(); }, 10s));
  EXPECT_EQ(mqtt["connected"], true);
  EXPECT_GE(mqtt["connects"], 2);
  EXPECT_EQ(mqtt["dropped_events"], 0);
  RecordProperty("most_queued_during_outage", std::to_string(most));
}

TEST_F(RobocleandMqtt, AZoneRemovedFromTheConfigHasItsButtonRemoved) {
  start_daemon("[[zones]]\nid = 61\nname = \"Old apron\"\nrect = [4, 9, 6, 11]\n");
  const std::string topic = "homeassistant/button/roboclean_plant_zone_61_clean/config";
  auto ha = client("homeassistant", "ha-pw", "ha");
  ha->subscribe("homeassistant/+/+/config");
  ASSERT_TRUE(ha->wait_for(topic, [](const ReceivedMessage& m) { return !m.payload.empty(); }));
  daemon_->kill(SIGTERM);
  daemon_->wait();
  start_daemon();
  EXPECT_TRUE(ha->wait_for(topic, [](const ReceivedMessage& m) { return m.payload.empty(); }))
      << daemon_->output();
  // A newcomer sees no retained config for it any more.
  auto later = client("homeassistant", "ha-pw", "ha2");
  later->subscribe("homeassistant/+/+/config");
  ASSERT_TRUE(eventually([&] { return later->messages().size() >= 24; }, 10s));
  EXPECT_EQ(later->count([&](const ReceivedMessage& m) { return m.topic == topic; }), 0u);
}

}  // namespace
