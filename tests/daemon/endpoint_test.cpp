// parse_endpoint: the listen/connect syntax of the config and the command line, hostile input
// included; and api.listen / api.socket in a configuration file.
#include "base/endpoint.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon/config/config_load.hpp"
#include "tests/support/temp_dir.hpp"

namespace roboclean {
// Readable failures instead of gtest's byte dump.
void PrintTo(const Endpoint& e, std::ostream* os) {
  *os << e.to_string();
}
}  // namespace roboclean

namespace {

using ::testing::HasSubstr;
using namespace roboclean;
using namespace roboclean::config;

std::string error_of(std::string_view text) {
  auto e = parse_endpoint(text);
  return e ? "parsed as " + e->to_string() : e.error().message;
}

TEST(Endpoint, ReadsHostPortAsTheShippedConfigsWriteIt) {
  EXPECT_EQ(parse_endpoint("127.0.0.1:8377"), Endpoint::tcp("127.0.0.1", 8377));
  EXPECT_EQ(parse_endpoint("localhost:0"), Endpoint::tcp("localhost", 0));
  EXPECT_EQ(parse_endpoint("0.0.0.0:65535"), Endpoint::tcp("0.0.0.0", 65535));
  EXPECT_EQ(parse_endpoint("robot-hub.factory_1.example:80"),
            Endpoint::tcp("robot-hub.factory_1.example", 80));
}

TEST(Endpoint, ReadsIpv6InBracketsAndKeepsTheAddressBare) {
  auto e = parse_endpoint("[::1]:8377");
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e->host, "::1");
  EXPECT_EQ(e->port, 8377);
  EXPECT_EQ(e->to_string(), "[::1]:8377");
  EXPECT_EQ(e->url(), "http://[::1]:8377");
  EXPECT_EQ(parse_endpoint("[fe80::1%eth0]:80"), Endpoint::tcp("fe80::1%eth0", 80));
}

TEST(Endpoint, ReadsUnixSocketPaths) {
  EXPECT_EQ(parse_endpoint("unix:/run/roboclean/api.sock"),
            Endpoint::unix_socket("/run/roboclean/api.sock"));
  EXPECT_EQ(Endpoint::unix_socket("/run/x.sock").url(), "unix:/run/x.sock");
  EXPECT_THAT(error_of("unix:"), HasSubstr("socket path is empty"));
  EXPECT_THAT(error_of("unix:/" + std::string(kMaxSocketPath, 'a')), HasSubstr("at most 107"));
  EXPECT_TRUE(parse_endpoint("unix:/" + std::string(kMaxSocketPath - 1, 'a')));
  EXPECT_THAT(error_of(std::string("unix:/a\0b", 9)), HasSubstr("NUL"));
}

TEST(Endpoint, WhatItPrintsItReadsBack) {
  for (const Endpoint& e : {Endpoint::tcp("127.0.0.1", 8377), Endpoint::tcp("::1", 0),
                            Endpoint::tcp("localhost", 65535), Endpoint::unix_socket("/a b/c")}) {
    EXPECT_EQ(parse_endpoint(e.to_string()), e) << e.to_string();
  }
}

TEST(Endpoint, RejectsBadPortsSayingWhy) {
  EXPECT_THAT(error_of("127.0.0.1:65536"), HasSubstr("port 65536 is out of range 0-65535"));
  EXPECT_THAT(error_of("127.0.0.1:99999999999999999999"), HasSubstr("out of range"));
  EXPECT_THAT(error_of("127.0.0.1:-1"), HasSubstr("port \"-1\" is not a number"));
  EXPECT_THAT(error_of("127.0.0.1:+80"), HasSubstr("not a number"));
  EXPECT_THAT(error_of("127.0.0.1:80x"), HasSubstr("not a number"));
  EXPECT_THAT(error_of("127.0.0.1: 80"), HasSubstr("not a number"));
  EXPECT_THAT(error_of("127.0.0.1:"), HasSubstr("port is missing"));
  EXPECT_THAT(error_of("127.0.0.1"), HasSubstr("no port"));
  EXPECT_THAT(error_of("[::1]"), HasSubstr("no port"));
  EXPECT_EQ(parse_port("0"), 0);
  EXPECT_EQ(parse_port("00080"), 80);
}

TEST(Endpoint, RejectsBadHostsSayingWhy) {
  EXPECT_THAT(error_of(""), HasSubstr("empty"));
  EXPECT_THAT(error_of(":8377"), HasSubstr("host is empty"));
  EXPECT_THAT(error_of("::1:8377"), HasSubstr("IPv6 address goes in brackets"));
  EXPECT_THAT(error_of("[::1:8377"), HasSubstr("closing bracket"));
  EXPECT_THAT(error_of("[]:8377"), HasSubstr("host is empty"));
  EXPECT_THAT(error_of("[127.0.0.1]:8377"), HasSubstr("not an IPv6 address"));
  EXPECT_THAT(error_of("[::1]]:8377"), HasSubstr("not an IPv6 address"));
  EXPECT_THAT(error_of("http://127.0.0.1:8377"), HasSubstr("a URL, not an address"));
  EXPECT_THAT(error_of("exa mple:80"), HasSubstr("only letters, digits"));
  EXPECT_THAT(error_of("host/path:80"), HasSubstr("only letters, digits"));
  EXPECT_THAT(error_of(std::string(kMaxHostName + 1, 'a') + ":80"), HasSubstr("at most 253"));
  EXPECT_TRUE(parse_endpoint(std::string(kMaxHostName, 'a') + ":80"));
  EXPECT_THAT(error_of(std::string(100'000, ':')), HasSubstr("100000 characters long"));
}

TEST(Endpoint, ApiSettingsInAConfigurationAreParsedOnceWithLocatedErrors) {
  roboclean::testing::TempDir dir;
  auto load = [&](const std::string& api) {
    const std::string src = ROBOCLEAN_SOURCE_DIR;
    std::string main = dir.write("roboclean.toml",
                                 "config_version = 1\n[backend.simulator]\n"
                                 "map = \"" +
                                     src +
                                     "/config/factory.map\"\n"
                                     "[factory]\nzones_file = \"" +
                                     src + "/config/factory.zones.toml\"\n[api]\n" + api);
    LoadOptions o;
    o.path = main;
    o.env.state_directory = dir / "state";
    return load_config(o);
  };
  auto ok = load("listen = [\"[::1]:0\", \"127.0.0.1:8377\"]\n");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->api.listen,
            (std::vector<Endpoint>{Endpoint::tcp("::1", 0), Endpoint::tcp("127.0.0.1", 8377)}));

  auto bad = load("listen = [\"[::1\", \"unix:/run/x.sock\"]\nsocket = \"/" +
                  std::string(200, 's') + "\"\n");
  ASSERT_FALSE(bad);
  const std::string& m = bad.error().message;
  EXPECT_THAT(m, HasSubstr(":7:10: api.listen: \"[::1\" is not HOST:PORT: "));
  EXPECT_THAT(m, HasSubstr("api.listen: \"unix:/run/x.sock\": a Unix socket goes in api.socket"));
  EXPECT_THAT(m, HasSubstr(":8:10: api.socket: the socket path is 201 characters long"));
}

}  // namespace
