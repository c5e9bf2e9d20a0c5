#include "neato_client/signing.hpp"

#include <gtest/gtest.h>

#include <clocale>
#include <locale>

namespace roboclean::neato {
namespace {

using namespace std::chrono;

TimePoint at(int y, unsigned mo, unsigned d, int h, int mi, int s) {
  return TimePoint{sys_days{year{y} / mo / d} + hours{h} + minutes{mi} + seconds{s}};
}

// The published vectors of neato-api.md §3.3.
TEST(Signing, JsSdkVector) {
  EXPECT_EQ(nucleo_signature("1234567890", "Tue, 15 Sep 2015 15:25:12 GMT", R"({"my":"message"})",
                             "secret-key"),
            "c97178e4480ebe2e2246051a0e9cee4e347c5bc8edfbea1e221f2e9c2d6b6610");
}

TEST(Signing, RubyGemVectorLowerCasesTheSerialAndKeepsTheKeyAsText) {
  EXPECT_EQ(nucleo_signature("OPS39348-C0BCB237AC0F", "Tue, 09 Feb 2016 18:06:56 GMT",
                             R"({"reqId":"1","cmd":"getRobotState"})",
                             "702FA35268D2792B2AAF9510B47756D8"),
            "f93e6a50c3134706ae875adfabc9a14f0cc61e1b11b111499b4e6eeb1f69da70");
}

TEST(Signing, RawHmac) {
  EXPECT_EQ(hmac_sha256_hex("key", "value"),
            "90fbfcf15e74a36b89dbdb2a721d9aecffdfdddc5c83e27f7592594f71932481");
}

TEST(Signing, BodyBytesMatterToTheSignature) {
  const char* date = "Wed, 08 Apr 2026 12:00:00 GMT";
  const char* key = "0123456789ABCDEF0123456789ABCDEF";
  EXPECT_EQ(nucleo_signature("OPS01234-0123456789AB", date,
                             R"({"reqId":"1","cmd":"getRobotState"})", key),
            "e6a3ab3fbb40bb2d864acd98673464a8e705d8f05ab842728f52996b56e85327");
  EXPECT_EQ(nucleo_signature("OPS01234-0123456789AB", date,
                             R"({"reqId": "1", "cmd": "getRobotState"})", key),
            "c629baac3f4cfe81ca53a0cc7d8794a3ce3b82d9cc6313d96483fb642e10b1ad");
}

TEST(HttpDate, Rfc1123InEnglish) {
  EXPECT_EQ(http_date(at(2015, 9, 15, 15, 25, 12)), "Tue, 15 Sep 2015 15:25:12 GMT");
  EXPECT_EQ(http_date(at(2016, 2, 9, 18, 6, 56)), "Tue, 09 Feb 2016 18:06:56 GMT");
  EXPECT_EQ(http_date(at(2026, 4, 8, 12, 0, 0) + milliseconds(999)),
            "Wed, 08 Apr 2026 12:00:00 GMT");
}

TEST(HttpDate, IgnoresTheProcessLocale) {
  // Whatever non-C locale this machine has; a localised Date gets HTTP 400 from Nucleo.
  const char* set = nullptr;
  for (const char* name : {"de_DE.UTF-8", "fr_FR.UTF-8", "C.UTF-8"})
    if ((set = std::setlocale(LC_ALL, name)) != nullptr) break;
  EXPECT_EQ(http_date(at(2024, 12, 1, 0, 0, 0)), "Sun, 01 Dec 2024 00:00:00 GMT");
  std::setlocale(LC_ALL, "C");
}

TEST(HttpDate, ParsesWhatItWritesAndNothingElse) {
  TimePoint t;
  ASSERT_TRUE(parse_http_date("Tue, 15 Sep 2015 15:25:12 GMT", t));
  EXPECT_EQ(t, at(2015, 9, 15, 15, 25, 12));
  EXPECT_FALSE(parse_http_date("Di, 15 Sep 2015 15:25:12 GMT", t));
  EXPECT_FALSE(parse_http_date("Wed, 15 Sep 2015 15:25:12 GMT", t));  // wrong weekday
  EXPECT_FALSE(parse_http_date("Tue, 15 Sep 2015 15:25:12 UTC", t));
  EXPECT_FALSE(parse_http_date("Tue, 31 Feb 2015 15:25:12 GMT", t));
  EXPECT_FALSE(parse_http_date("", t));
}

}  // namespace
}  // namespace roboclean::neato
