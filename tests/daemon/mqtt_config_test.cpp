// [mqtt] in a configuration file: the broker, its TLS files and password, the prefixes and the
// keepalive, every error located; plain MQTT to another machine refused unless asked for.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon/config/config_load.hpp"
#include "tests/daemon/section_config.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using namespace roboclean;
using namespace roboclean::config;

class MqttConfig : public ::testing::Test {
 protected:
  Result<DaemonConfig> load(const std::string& mqtt) {
    return roboclean::testing::load_with_section(dir_, "mqtt", mqtt);
  }
  roboclean::testing::TempDir dir_;
};

TEST_F(MqttConfig, WithoutTheSectionThereIsNoMqtt) {
  const std::string src = ROBOCLEAN_SOURCE_DIR;
  LoadOptions o;
  o.path = src + "/config/roboclean.sim.toml";
  o.env.state_directory = dir_ / "state";
  auto c = load_config(o);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_FALSE(c->mqtt.enabled);
}

TEST_F(MqttConfig, AFullSectionIsReadWithItsSecretAndDefaults) {
  dir_.write("credentials/mqtt-password", "s3cret\n", 0600);
  std::string ca = dir_.write("ca.crt", "not checked here\n");
  auto c = load("broker = \"mqtts://broker.plant:8884\"\nca_file = \"" + ca +
                "\"\nusername = \"roboclean\"\npassword_credential = \"mqtt-password\"\n"
                "client_id = \"hall-b\"\ntopic_prefix = \"plant/cleaning\"\n");
  ASSERT_TRUE(c) << c.error().message;
  const MqttSettings& m = c->mqtt;
  EXPECT_TRUE(m.enabled);
  EXPECT_EQ(m.broker, (mqtt::BrokerAddress{"broker.plant", 8884, true}));
  EXPECT_EQ(m.password.reveal(), "s3cret");
  EXPECT_EQ(m.client_id, "hall-b");
  EXPECT_EQ(m.topic_prefix, "plant/cleaning");
  EXPECT_EQ(m.discovery_prefix, "homeassistant");
  EXPECT_EQ(m.keepalive, Duration(30'000));
  auto off = load("broker = \"mqtt://127.0.0.1\"\ndiscovery_prefix = \"\"\n");
  ASSERT_TRUE(off) << off.error().message;
  EXPECT_EQ(off->mqtt.discovery_prefix, "");
}

TEST_F(MqttConfig, PlainMqttToAnotherMachineMustBeAskedFor) {
  auto refused = load("broker = \"mqtt://broker.plant\"\n");
  ASSERT_FALSE(refused);
  EXPECT_THAT(refused.error().message, HasSubstr(":7:10: mqtt.broker: \"mqtt://broker.plant\" is "
                                                 "not on this machine and mqtt:// is plain text"));
  auto allowed = load("broker = \"mqtt://broker.plant\"\nallow_plaintext = true\n");
  ASSERT_TRUE(allowed) << allowed.error().message;
  EXPECT_TRUE(load("broker = \"mqtt://[::1]:1884\"\n"));
}

TEST_F(MqttConfig, EveryBadValueIsNamedWithItsPlace) {
  dir_.write("pw", "x", 0644);  // readable by others: refused, the value never shown
  auto bad = load(
      "broker = \"mqtts://b:0\"\nclient_id = \"robo clean\"\npassword_file = \"" + (dir_ / "pw") +
      "\"\ntopic_prefix = \"plant/+/x\"\ndiscovery_prefix = \"ha/\"\nkeepalive = \"2s\"\n"
      "cert_file = \"" +
      dir_.write("c.crt", "x") + "\"\nsurprise = 1\n");
  ASSERT_FALSE(bad);
  const std::string& e = bad.error().message;
  EXPECT_THAT(e, HasSubstr("mqtt.broker: \"mqtts://b:0\": \"0\" is not a port"));
  EXPECT_THAT(e, HasSubstr("mqtt.client_id: 1 to 64 of"));
  EXPECT_THAT(e, HasSubstr("mqtt.username: missing: a password needs a username"));
  EXPECT_THAT(e, HasSubstr("mqtt.password_file:"));
  EXPECT_THAT(e, HasSubstr("mqtt.topic_prefix: +, # and NUL"));
  EXPECT_THAT(e, HasSubstr("mqtt.discovery_prefix: no leading or trailing /"));
  EXPECT_THAT(e, HasSubstr("mqtt.keepalive"));
  EXPECT_THAT(e, HasSubstr("mqtt.key_file: a client certificate needs both"));
  EXPECT_THAT(e, HasSubstr("mqtt.surprise"));
  EXPECT_THAT(load("username = \"u\"\n").error().message, HasSubstr("mqtt.broker: missing"));
  EXPECT_THAT(load("broker = \"mqtt://127.0.0.1\"\nca_file = \"" + dir_.write("ca", "x") + "\"\n")
                  .error()
                  .message,
              HasSubstr("mqtt.ca_file: only with an mqtts:// broker"));
}

}  // namespace
