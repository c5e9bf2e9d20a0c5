// [api] allow_remote, allowed_hosts and max_event_streams in a configuration file: off-loopback
// listening refused unless asked for, with located errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon/api/host_check.hpp"
#include "daemon/config/config_load.hpp"
#include "tests/daemon/section_config.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using ::testing::HasSubstr;
using namespace roboclean;
using namespace roboclean::config;

class ApiConfig : public ::testing::Test {
 protected:
  Result<DaemonConfig> load(const std::string& api) {
    return roboclean::testing::load_with_section(dir_, "api", api);
  }
  roboclean::testing::TempDir dir_;
};

TEST_F(ApiConfig, ListeningOffLoopbackMustBeAskedFor) {
  auto refused = load("listen = [\"0.0.0.0:8377\"]\n");
  ASSERT_FALSE(refused);
  EXPECT_THAT(refused.error().message,
              HasSubstr(":7:10: api.listen: \"0.0.0.0:8377\" is not a loopback address"));
  EXPECT_THAT(refused.error().message, HasSubstr("allow_remote = true"));
  auto allowed = load("listen = [\"0.0.0.0:8377\"]\nallow_remote = true\n");
  ASSERT_TRUE(allowed) << allowed.error().message;
  EXPECT_TRUE(allowed->api.allow_remote);
  auto loopback = load("listen = [\"127.0.0.2:1\", \"[::1]:2\", \"localhost:3\"]\n");
  ASSERT_TRUE(loopback) << loopback.error().message;
  EXPECT_FALSE(loopback->api.allow_remote);
  EXPECT_EQ(loopback->api.max_event_streams, 32);
}

TEST_F(ApiConfig, AllowedHostsAndStreamCapAreChecked) {
  auto ok = load("allowed_hosts = [\"robots.factory.lan\"]\nmax_event_streams = 4\n");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->api.allowed_hosts, std::vector<std::string>{"robots.factory.lan"});
  EXPECT_EQ(ok->api.max_event_streams, 4);
  auto bad = load("allowed_hosts = [\"evil.example:80\", \"\"]\nmax_event_streams = 0\n");
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error().message, HasSubstr("api.allowed_hosts: \"evil.example:80\" is not"));
  EXPECT_THAT(bad.error().message, HasSubstr("api.max_event_streams"));
}

TEST(HostCheck, NamesLoopbackLiteralsAndTheConfiguredOnly) {
  api::HostCheck hosts({"robots.lan"});
  for (const char* ok : {"localhost", "LocalHost:8377", "127.0.0.1", "127.9.9.9:1", "[::1]:8377",
                         "10.0.0.7", "[fe80::1]", "robots.lan", "ROBOTS.LAN:8377", "x.localhost"}) {
    EXPECT_TRUE(hosts.allows(ok)) << ok;
  }
  for (const char* bad : {"", "evil.example", "robots.lan.evil", "[::1", "[::1]x", "127.0.0.1.x",
                          "localhost.evil", ":8377"}) {
    EXPECT_FALSE(hosts.allows(bad)) << bad;
  }
  EXPECT_TRUE(api::is_loopback_host("::1"));
  EXPECT_FALSE(api::is_loopback_host("0.0.0.0"));
  EXPECT_FALSE(api::is_loopback_host("128.0.0.1"));
}

}  // namespace
