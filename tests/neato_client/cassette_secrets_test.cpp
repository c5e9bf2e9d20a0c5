#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "neato_client/nucleo_client.hpp"
#include "neato_client/recording_transport.hpp"
#include "neato_client/signing.hpp"
#include "tests/neato_client/test_support.hpp"

namespace roboclean::neato {
namespace {

using nlohmann::json;

TEST(CassetteSecrets, NoCommittedCassetteHoldsASecret) {
  const auto dir = std::filesystem::path(ROBOCLEAN_SOURCE_DIR) / "tests/neato_client/cassettes";
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path());
    std::stringstream ss;
    ss << in.rdbuf();
    json c = json::parse(ss.str(), nullptr, false);
    ASSERT_FALSE(c.is_discarded()) << entry.path();
    ASSERT_TRUE(c.contains("interactions")) << entry.path();
    for (const auto& p : scan_cassette_for_secrets(c))
      ADD_FAILURE() << entry.path() << p;
    ++files;
  }
  EXPECT_GE(files, 10u);
}

TEST(CassetteSecrets, TheScannerCatchesPlantedSecrets) {
  const std::vector<json> bad = {
      {{"password", "hunter2"}},
      {{"x", {{"secret_key", "0123456789ABCDEF0123456789ABCDEF"}}}},
      {{"headers", {{"Authorization", "Token token=abc"}}}},
      {{"note", "mail me at someone@example.com"}},
      {{"body", "token 0123456789abcdef0123456789abcdef0123"}},
  };
  for (const auto& c : bad)
    EXPECT_FALSE(scan_cassette_for_secrets(c).empty()) << c.dump();
  EXPECT_TRUE(scan_cassette_for_secrets(
                  {{"password", "${PASSWORD}"}, {"Authorization", "Bearer ${ACCESS_TOKEN}"}})
                  .empty());
}

TEST(CassetteSecrets, RecordModeScrubsEverySecret) {
  const std::string secret = "C0FFEE0123456789ABCDEF0123456789", token = "sEss10n-t0k3n-xyz";
  testing::FakeTransport inner([&](const HttpRequest& r) -> Result<HttpResponse> {
    if (r.url.ends_with("/sessions")) return testing::json_response(200, {{"access_token", token}});
    if (r.url.ends_with("/robots"))
      return testing::json_response(200,
                                    json::array({{{"serial", "OPS1"},
                                                  {"secret_key", secret},
                                                  {"nucleo_url", "https://nucleo.example:4443"},
                                                  {"name", "R"}}}));
    return testing::json_response(200, {{"result", "ok"}, {"state", 1}});
  });
  RecordingTransport rec(inner, {{"s3cr3t-pw", "${PASSWORD}"}, {"ops@corp.example", "${EMAIL}"}});
  ASSERT_TRUE(rec.perform({"POST",
                           "https://beehive.example/sessions",
                           {},
                           R"({"email":"ops@corp.example","password":"s3cr3t-pw",)"
                           R"("platform":"ios","token":"abc"})",
                           "b"}));
  ASSERT_TRUE(rec.perform({"GET",
                           "https://beehive.example/users/me/robots",
                           {{"Authorization", "Token token=" + token}},
                           "",
                           "b"}));
  NeatoRobot robot{"OPS1", "R", "", secret, "https://nucleo.example:4443", {}};
  ASSERT_TRUE(rec.perform(nucleo_request(robot, "neato", nucleo_body("getRobotState", nullptr),
                                         "Wed, 08 Apr 2026 12:00:00 GMT")));
  const json c = rec.cassette("test");
  const std::string text = c.dump();
  for (const std::string& s :
       {secret, token, std::string("s3cr3t-pw"), std::string("ops@corp.example")})
    EXPECT_EQ(text.find(s), std::string::npos) << s;
  EXPECT_TRUE(scan_cassette_for_secrets(c).empty()) << text;
  EXPECT_EQ(c["robots"]["OPS1"], "${SECRET_KEY_1}");
  EXPECT_EQ(c["interactions"][1]["request"]["headers"]["Authorization"],
            "Token token=${ACCESS_TOKEN}");
  EXPECT_EQ(c["interactions"][2]["request"]["path"], "/vendors/neato/robots/OPS1/messages");
}

}  // namespace
}  // namespace roboclean::neato
