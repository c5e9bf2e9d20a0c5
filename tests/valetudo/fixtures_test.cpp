// The client and parsers against replies recorded from the real Valetudo (2026.08.0, its
// MockValetudoRobot): fixtures/README.md says how they were made and what they showed.
#include <gtest/gtest.h>

#include <deque>
#include <fstream>
#include <map>
#include <sstream>

#include "valetudo_client/valetudo_client.hpp"

namespace roboclean::valetudo {
namespace {

using nlohmann::json;

std::string read_fixture(const std::string& name) {
  std::ifstream in(std::string(ROBOCLEAN_SOURCE_DIR) + "/tests/valetudo/fixtures/" + name);
  EXPECT_TRUE(in) << name;
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// "HTTP/1.1 200 OK\r?\nHeader: v\n...\n\nbody" into a response.
neato::HttpResponse response(const std::string& name) {
  const std::string text = read_fixture(name + ".response.txt");
  neato::HttpResponse r;
  const size_t blank = text.find("\n\n");
  EXPECT_NE(blank, std::string::npos) << name;
  std::istringstream head(text.substr(0, blank));
  std::string line;
  std::getline(head, line);
  r.status = std::stoi(line.substr(line.find(' ') + 1, 3));
  while (std::getline(head, line)) {
    const size_t colon = line.find(':');
    std::string key = line.substr(0, colon);
    for (char& c : key)
      c = char(std::tolower(static_cast<unsigned char>(c)));
    r.headers.emplace_back(key, line.substr(colon + 2));
  }
  r.body = text.substr(blank + 2);
  return r;
}

std::string body_of_request(const std::string& name) {
  const std::string text = read_fixture(name + ".request.txt");
  return text.substr(text.find("\n\n") + 2);
}

// Answers each "METHOD path" with the next fixture queued for it; records what was sent.
class ReplayTransport final : public neato::HttpTransport {
 public:
  void queue(const std::string& request, const std::string& fixture) {
    replies_[request].push_back(fixture);
  }
  Result<neato::HttpResponse> perform(const neato::HttpRequest& r) override {
    const std::string path = r.url.substr(r.url.find('/', r.url.find("://") + 3));
    const std::string key = r.method + " " + path;
    sent.push_back({key, r.body});
    auto& q = replies_[key];
    if (q.empty()) return fail(Errc::Transport, key + ": no fixture queued");
    auto reply = response(q.front());
    if (q.size() > 1) q.pop_front();  // the last one answers again
    return reply;
  }
  std::vector<std::pair<std::string, std::string>> sent;

 private:
  std::map<std::string, std::deque<std::string>> replies_;
};

constexpr const char* kAttributes = "GET /api/v2/robot/state/attributes";
constexpr const char* kBasic = "PUT /api/v2/robot/capabilities/BasicControlCapability";
constexpr const char* kZone = "PUT /api/v2/robot/capabilities/ZoneCleaningCapability";

class FixturesTest : public ::testing::Test {
 protected:
  ReplayTransport transport;
  ValetudoClient client{
      1, {"http://127.0.0.1:8080", "", "", {}, ""}, transport, {}, [](Duration) {}};
};

TEST_F(FixturesTest, EveryRecordedStateReadsAsTheAgentsExpect) {
  struct Case {
    const char* fixture;
    RobotState state;
    bool docked, cleaning;
  };
  for (const Case& c : {Case{"state-attributes-initial", RobotState::Idle, true, false},
                        Case{"state-attributes-cleaning", RobotState::Busy, false, true},
                        Case{"state-attributes-paused", RobotState::Paused, false, false},
                        Case{"state-attributes-returning", RobotState::Busy, false, false},
                        Case{"state-attributes-docked", RobotState::Idle, true, false},
                        Case{"state-attributes-after-stop", RobotState::Idle, false, false}}) {
    SCOPED_TRACE(c.fixture);
    json body = json::parse(response(c.fixture).body);
    auto a = parse_attributes(body, "robot 1");
    ASSERT_TRUE(a) << a.error().message;
    RobotStatus s = to_status(*a);
    EXPECT_EQ(s.state, c.state);
    EXPECT_EQ(s.docked, c.docked);
    EXPECT_EQ(is_cleaning(s), c.cleaning);
    EXPECT_TRUE(s.error.empty()) << s.error;  // attachments all "attached: false" on the mock
    EXPECT_GT(s.charge, 90);
  }
}

TEST_F(FixturesTest, TheRealMapGivesTheRobotAndItsCharger) {
  auto pose = parse_map_pose(json::parse(read_fixture("map-trimmed.json")), "robot 1");
  ASSERT_TRUE(pose) << pose.error().message;
  ASSERT_TRUE(pose->robot);
  EXPECT_EQ(pose->robot->x, 1050);
  EXPECT_EQ(pose->robot->y, 1050);
  EXPECT_EQ(pose->angle, 180);
  ASSERT_TRUE(pose->charger);
  EXPECT_EQ(pose->charger->y, 1000);
  EXPECT_EQ(pose->map_id, "");  // the mock gives no vendorMapId
}

TEST_F(FixturesTest, IdentityZoneLimitsAndCommandsThroughTheClient) {
  transport.queue("GET /api/v2/robot", "robot");
  transport.queue("GET /api/v2/robot/capabilities/ZoneCleaningCapability/properties",
                  "zonecleaning-properties");
  transport.queue(kBasic, "basiccontrol-start");
  transport.queue("PUT /api/v2/robot/capabilities/LocateCapability", "locate");
  auto id = client.identity();
  ASSERT_TRUE(id) << id.error().message;
  EXPECT_EQ(id->manufacturer, "Valetudo");
  EXPECT_EQ(id->model, "MockValetudoRobot");
  EXPECT_EQ(client.zone_count(), 1);
  EXPECT_TRUE(client.command(Command::Start));
  EXPECT_EQ(transport.sent.back().second, body_of_request("basiccontrol-start"));
  EXPECT_TRUE(client.locate());
}

TEST_F(FixturesTest, OurZoneRequestIsTheOneTheRealServerTook) {
  transport.queue(kZone, "zonecleaning-clean");
  ASSERT_TRUE(client.command(Command::Zone, {{2000, 1500, 2400, 1800}}));
  EXPECT_EQ(json::parse(transport.sent.back().second),
            json::parse(body_of_request("zonecleaning-clean")));
}

TEST_F(FixturesTest, ARefusedZoneIsRejectedWithTheRobotsWordsAfterAStateCheck) {
  transport.queue(kZone, "zonecleaning-missing-pD");
  transport.queue(kAttributes, "state-attributes-after-zoneclean");
  auto r = client.command(Command::Zone, {{2000, 1500, 2400, 1800}});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Rejected);
  EXPECT_EQ(r.error().message,
            "robot 1 (http://127.0.0.1:8080): zone clean: refused by the robot: Invalid Zone "
            "points data; the robot's state shows it was not carried out");
}

TEST_F(FixturesTest, CredentialsMissingCapabilitiesAndAServerErrorAreNamed) {
  transport.queue("GET /api/v2/robot", "auth-robot-wrong-credentials");
  auto denied = client.identity();
  ASSERT_FALSE(denied);
  EXPECT_EQ(denied.error().code, Errc::Rejected);
  EXPECT_NE(denied.error().message.find("refused the credentials"), std::string::npos);

  transport.queue("GET /api/v2/robot/capabilities/ZoneCleaningCapability/properties",
                  "unknown-capability");
  auto missing = client.zone_count();
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Errc::Unsupported);
  EXPECT_NE(missing.error().message.find("not offered by this robot"), std::string::npos);

  // A 500 that is not a JSON string (the server's own failure) is still settled by the state.
  transport.queue(kBasic, "basiccontrol-malformed-json");
  transport.queue(kAttributes, "state-attributes-paused");
  EXPECT_TRUE(client.command(Command::Pause));
}

}  // namespace
}  // namespace roboclean::valetudo
