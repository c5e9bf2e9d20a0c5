// The state stream's bytes read into events (SseParser), and an event's data into attributes.
#include "valetudo_client/event_stream.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "base/caught.hpp"
#include "tests/support/eventually.hpp"
#include "valetudo_client/attribute_follower.hpp"

namespace roboclean::valetudo {
namespace {

struct Fed {
  std::vector<SseEvent> events;
  Result<void> result;
};

// The bytes in chunks of @p chunk (0: all at once).
Fed feed(std::string_view bytes, size_t chunk = 0, size_t cap = 1 << 16) {
  SseParser parser(cap);
  Fed fed;
  const auto keep = [&](const SseEvent& e) { fed.events.push_back(e); };
  if (chunk == 0) chunk = bytes.size() == 0 ? 1 : bytes.size();
  for (size_t at = 0; at < bytes.size() && fed.result; at += chunk)
    fed.result = parser.feed(bytes.substr(at, chunk), keep);
  return fed;
}

const std::string kPush =
    "event: StateAttributesUpdated\r\n"
    "data: [{\"__class\":\"StatusStateAttribute\",\"value\":\"cleaning\",\"flag\":\"zone\"}]\r\n"
    "\r\n"
    ": sse-keep-alive\r\n"
    "event: StateAttributesUpdated\r\n"
    "data: [{\"__class\":\"StatusStateAttribute\",\"value\":\"docked\",\"flag\":\"none\"}]\r\n"
    "\r\n";

TEST(SseParser, EventsAreTheSameHoweverTheBytesAreCut) {
  const Fed whole = feed(kPush);
  ASSERT_TRUE(whole.result);
  ASSERT_EQ(whole.events.size(), 2u);
  EXPECT_EQ(whole.events[0].type, "StateAttributesUpdated");
  EXPECT_NE(whole.events[0].data.find("\"cleaning\""), std::string::npos);
  EXPECT_NE(whole.events[1].data.find("\"docked\""), std::string::npos);
  // Every chunk size, a CRLF cut between its CR and its LF included.
  for (size_t chunk = 1; chunk < 40; ++chunk) {
    const Fed cut = feed(kPush, chunk);
    ASSERT_TRUE(cut.result) << chunk;
    ASSERT_EQ(cut.events.size(), 2u) << chunk;
    EXPECT_EQ(cut.events[0].data, whole.events[0].data) << chunk;
    EXPECT_EQ(cut.events[1].data, whole.events[1].data) << chunk;
  }
}

TEST(SseParser, LfCrAndCrlfAllEndALine) {
  for (const char* eol : {"\n", "\r", "\r\n"}) {
    const std::string e(eol);
    const Fed fed = feed("event: X" + e + "data: 1" + e + e + "data: 2" + e + e, 1);
    ASSERT_TRUE(fed.result) << int(eol[0]);
    ASSERT_EQ(fed.events.size(), 2u) << int(eol[0]);
    EXPECT_EQ(fed.events[0].type, "X");
    EXPECT_EQ(fed.events[0].data, "1");
    EXPECT_EQ(fed.events[1].type, "message");  // the type is the event's own, not carried on
    EXPECT_EQ(fed.events[1].data, "2");
  }
}

TEST(SseParser, CommentsAndEventsWithoutDataDispatchNothing) {
  const Fed fed =
      feed(": sse-keep-alive\n\n: sse-keep-alive\n\nevent: Lonely\n\nid: 7\nretry: 10\n\n");
  ASSERT_TRUE(fed.result);
  EXPECT_TRUE(fed.events.empty());
  // An event not ended by a blank line is not dispatched yet.
  EXPECT_TRUE(feed("data: half").events.empty());
}

TEST(SseParser, DataLinesJoinWithNewlinesAndLoseOneLeadingSpaceOnly) {
  const Fed fed = feed("data:a\ndata:  b\ndata\ndata: c:d\n\n");
  ASSERT_TRUE(fed.result);
  ASSERT_EQ(fed.events.size(), 1u);
  EXPECT_EQ(fed.events[0].data, "a\n b\n\nc:d");
}

TEST(SseParser, AnEventOverTheCapIsAnError) {
  const std::string big = "data: " + std::string(200, 'x') + "\n\n";
  EXPECT_TRUE(feed(big, 7, 256).result);
  // Over the cap: one long line, and many lines that add up.
  const Fed line = feed(big, 7, 100);
  ASSERT_FALSE(line.result);
  EXPECT_EQ(line.result.error().code, Errc::Protocol);
  EXPECT_NE(line.result.error().message.find("over 100 bytes"), std::string::npos);
  std::string lines;
  for (int i = 0; i < 30; ++i)
    lines += "data: 0123456789\n";
  EXPECT_FALSE(feed(lines + "\n", 5, 200).result);
  EXPECT_TRUE(feed(lines + "\n", 5, 1000).result);
}

TEST(AttributeEvent, TheDataIsTheAttributeArray) {
  const Fed fed = feed(kPush);
  ASSERT_EQ(fed.events.size(), 2u);
  auto cleaning = parse_attribute_event(fed.events[0].data, "robot 1");
  ASSERT_TRUE(cleaning) << cleaning.error().message;
  EXPECT_TRUE(is_cleaning(to_status(*cleaning)));
  auto docked = parse_attribute_event(fed.events[1].data, "robot 1");
  ASSERT_TRUE(docked);
  EXPECT_FALSE(is_cleaning(to_status(*docked)));
  auto bad = parse_attribute_event("[{\"__class\":", "robot 4 (http://10.0.0.4)");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "robot 4 (http://10.0.0.4): state event is not JSON");
  EXPECT_FALSE(parse_attribute_event("{\"value\":\"cleaning\"}", "robot 4"));
}

// An event source that throws from inside the stream, as a bug in a parser would.
class ThrowingSource final : public EventSource {
 public:
  Result<void> follow(const Request&, const OnEvent&, const KeepGoing&) override {
    ++calls;
    throw std::runtime_error("a parser bug");
  }
  std::atomic<int> calls{0};
};

TEST(AttributeFollower, AStreamThatThrowsIsCountedAndOpenedAgain) {
  const uint64_t caught = caught_counts()["valetudo"];
  ThrowingSource source;
  AttributeFollower follower(
      "robot 1", source, {}, [](const Attributes&) {}, Duration{1}, Duration{2});
  EXPECT_TRUE(
      roboclean::testing::eventually([&] { return source.calls >= 3; }, std::chrono::seconds(5)));
  follower.stop();
  EXPECT_GE(follower.counts().connects, 3u);
  EXPECT_GE(caught_counts()["valetudo"], caught + 3);
}

}  // namespace
}  // namespace roboclean::valetudo
