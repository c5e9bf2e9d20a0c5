// The command language: every example of issue 13 and its negations, on the bundled zones.
#include <gtest/gtest.h>

#include "speech/language/parser.hpp"

namespace roboclean::speech {
namespace {

using namespace std::chrono;

ParseContext factory() {
  ParseContext c;
  c.zones = {
      {1, "Oven hall", {"by the oven", "top floor"}, {4, 0, 41, 9}},
      {2, "Line 2", {"next to the coffee roaster", "along line two"}, {13, 11, 45, 19}},
      {3, "Packing aisle", {"by the packing line", "packing"}, {0, 23, 50, 30}},
      {4, "West wall", {"by the west wall", "loading door"}, {0, 9, 8, 30}},
      {5, "Roaster floor", {"under the roaster"}, {17, 34, 29, 40}},
      {6, "Flour silo", {"by the flour silo", "wheat store"}, {31, 34, 43, 40}},
      {7, "Mixer bay", {"next to the mixer"}, {46, 17, 60, 23}},
      {8, "Sieve corner", {"by the sieve"}, {8, 9, 13, 20}},
  };
  c.robots = {{1, ""}, {2, ""}, {3, ""}};
  c.now = sys_days{2024y / 5 / 1} + 10h;  // 10:00 UTC
  return c;
}

Intent parse(std::string_view text) {
  return parse_command(text, factory());
}

TEST(SpeechLanguage, CleansAZoneByAliasNameOrId) {
  EXPECT_EQ(describe(parse("clean next to the coffee roaster")), "clean zones=2");
  EXPECT_EQ(describe(parse("Clean the Oven hall, please")), "clean zones=1");
  EXPECT_EQ(describe(parse("clean zone three")), "clean zones=3");
  EXPECT_EQ(describe(parse("clean zone 3")), "clean zones=3");
  EXPECT_EQ(describe(parse("clean line two")), "clean zones=2");
  EXPECT_EQ(describe(parse("hoover by the sieve")), "clean zones=8");
  EXPECT_EQ(describe(parse("the packing aisle")), "clean zones=3");  // no verb: a zone alone
}

TEST(SpeechLanguage, FindsAZoneByTheWordsThatMatter) {
  EXPECT_EQ(describe(parse("clean near the oven")), "clean zones=1");
  EXPECT_EQ(describe(parse("clean near the roaster")), "clean zones=5");  // "under the roaster"
  EXPECT_EQ(describe(parse("clean by the mixers")), "clean zones=7");
}

TEST(SpeechLanguage, SeveralZonesMakeOneTaskEach) {
  EXPECT_EQ(describe(parse("clean the oven hall and the packing aisle")), "clean zones=1,3");
  EXPECT_EQ(describe(parse("clean zone one, zone two and zone four")), "clean zones=1,2,4");
  EXPECT_EQ(describe(parse("clean the oven hall and the oven hall")), "clean zones=1");
  EXPECT_EQ(describe(parse("clean the oven hall and the packing aisle but not the oven hall")),
            "clean zones=3");
}

TEST(SpeechLanguage, ARobotCanBeNamed) {
  EXPECT_EQ(describe(parse("robot 2 clean line 2")), "clean zones=2 robot=2");
  EXPECT_EQ(describe(parse("robot two, clean line two")), "clean zones=2 robot=2");
  EXPECT_EQ(describe(parse("clean the packing aisle with robot three")), "clean zones=3 robot=3");
  EXPECT_EQ(describe(parse("send robot 1 to clean the oven hall")), "clean zones=1 robot=1");
  Intent none = parse("robot 9 clean line 2");
  EXPECT_EQ(none.kind, IntentKind::NotUnderstood);
  EXPECT_EQ(none.reason, "there is no robot 9");
}

TEST(SpeechLanguage, UrgencyAndPriority) {
  EXPECT_EQ(describe(parse("clean next to the coffee roaster urgently")),
            "clean zones=2 priority=0");
  EXPECT_EQ(describe(parse("urgent: clean the oven hall")), "clean zones=1 priority=0");
  EXPECT_EQ(describe(parse("clean the oven hall with priority 4")), "clean zones=1 priority=4");
  EXPECT_EQ(describe(parse("clean the oven hall priority three")), "clean zones=1 priority=3");
  EXPECT_EQ(parse("clean the oven hall priority 5000").kind, IntentKind::NotUnderstood);
  EXPECT_FALSE(parse("clean the oven hall").priority);  // the speech default applies
}

TEST(SpeechLanguage, DeadlinesAreTimesFromTheInjectedNow) {
  ParseContext c = factory();
  Intent by = parse_command("clean line 2 by 3 pm", c);
  ASSERT_EQ(by.kind, IntentKind::Clean);
  EXPECT_EQ(by.deadline, next_time_of_day(c.now, 15 * 60));
  EXPECT_EQ(parse_command("clean line 2 by 3pm", c).deadline, by.deadline);
  EXPECT_EQ(parse_command("clean line 2 by three p.m.", c).deadline, by.deadline);
  EXPECT_EQ(parse_command("clean line 2 by 15:00", c).deadline, by.deadline);
  EXPECT_EQ(parse_command("clean line 2 by 3:30 pm", c).deadline,
            next_time_of_day(c.now, 15 * 60 + 30));
  EXPECT_EQ(parse_command("clean line 2 by noon", c).deadline, next_time_of_day(c.now, 12 * 60));
  EXPECT_EQ(parse_command("clean line 2 within 20 minutes", c).deadline, c.now + 20min);
  EXPECT_EQ(parse_command("clean line 2 within twenty minutes", c).deadline, c.now + 20min);
  EXPECT_EQ(parse_command("clean line 2 in 2 hours", c).deadline, c.now + 2h);
  EXPECT_EQ(parse_command("clean line 2 within an hour", c).deadline, c.now + 1h);
  EXPECT_EQ(parse_command("clean line 2 within half an hour", c).deadline, c.now + 30min);
  Intent both = parse_command("clean next to the coffee roaster urgently by 3 pm", c);
  EXPECT_EQ(both.priority, 0);
  EXPECT_EQ(both.deadline, by.deadline);
  EXPECT_EQ(both.zones, std::vector<ZoneId>{2});
  // "by" before a zone is not a deadline.
  EXPECT_FALSE(parse_command("clean by the oven", c).deadline);
}

TEST(SpeechLanguage, NegationNeverCleans) {
  EXPECT_EQ(describe(parse("don't clean next to the coffee roaster")), "negated zones=2");
  EXPECT_EQ(describe(parse("do not clean the oven hall")), "negated zones=1");
  EXPECT_EQ(describe(parse("please don't clean the oven hall urgently")), "negated zones=1");
  EXPECT_EQ(describe(parse("never clean zone three")), "negated zones=3");
  EXPECT_EQ(describe(parse("no need to clean the packing aisle")), "negated zones=3");
  EXPECT_EQ(describe(parse("robot 2 don't clean line 2")), "negated zones=2");
}

TEST(SpeechLanguage, CancelNeverCleans) {
  EXPECT_EQ(describe(parse("cancel the packing task")), "cancel zones=3");
  EXPECT_EQ(describe(parse("cancel cleaning the oven hall")), "cancel zones=1");
  EXPECT_EQ(describe(parse("cancel task 12")), "cancel task=12");
  EXPECT_EQ(describe(parse("stop cleaning the oven hall")), "cancel zones=1");
  EXPECT_EQ(describe(parse("call off the oven hall and line 2")), "cancel zones=1,2");
  EXPECT_EQ(parse("cancel the moon").kind, IntentKind::NotUnderstood);
}

TEST(SpeechLanguage, Queries) {
  EXPECT_EQ(describe(parse("where is robot 1")), "query where robot=1");
  EXPECT_EQ(describe(parse("where's robot one?")), "query where robot=1");
  EXPECT_EQ(describe(parse("what is robot 2 doing")), "query doing robot=2");
  EXPECT_EQ(describe(parse("how much battery does robot 3 have")), "query battery robot=3");
  EXPECT_EQ(describe(parse("robot 3 battery")), "query battery robot=3");
  EXPECT_EQ(describe(parse("what is left to clean")), "query remaining");
  EXPECT_EQ(describe(parse("any allergen alerts?")), "query alerts");
  EXPECT_EQ(describe(parse("are there any allergen alerts")), "query alerts");
  EXPECT_EQ(describe(parse("team status")), "query team team");
  EXPECT_EQ(describe(parse("where are the robots")), "query where team");
  ParseContext mic = factory();
  mic.here_robot = 2;
  EXPECT_EQ(describe(parse_command("where are you", mic)), "query where robot=2");
}

TEST(SpeechLanguage, ControlOneRobotOrTheTeam) {
  EXPECT_EQ(describe(parse("pause robot 2")), "control pause robot=2");
  EXPECT_EQ(describe(parse("robot 2 resume")), "control resume robot=2");
  EXPECT_EQ(describe(parse("send robot 2 home")), "control send_to_base robot=2");
  EXPECT_EQ(describe(parse("robot two go home")), "control send_to_base robot=2");
  EXPECT_EQ(describe(parse("send everyone home")), "control send_to_base team");
  EXPECT_EQ(describe(parse("stop cleaning")), "control stop team");
  EXPECT_EQ(describe(parse("stop all robots")), "control stop team");
  EXPECT_EQ(describe(parse("pause")), "control pause team");
  ParseContext mic = factory();
  mic.here_robot = 3;
  EXPECT_EQ(describe(parse_command("stop cleaning", mic)), "control stop robot=3");
  EXPECT_EQ(describe(parse("don't stop")), "negated");
  EXPECT_EQ(parse("pause the moon").kind, IntentKind::NotUnderstood);
}

TEST(SpeechLanguage, ConfirmationsAndHelp) {
  EXPECT_EQ(parse("yes").kind, IntentKind::Confirm);
  EXPECT_EQ(parse("robo clean, yes").kind, IntentKind::Confirm);
  EXPECT_EQ(parse("no").kind, IntentKind::Deny);
  EXPECT_EQ(parse("never mind").kind, IntentKind::Deny);
  EXPECT_EQ(parse("cancel").kind, IntentKind::Deny);
  EXPECT_EQ(parse("help").kind, IntentKind::Help);
}

TEST(SpeechLanguage, HereIsTheMicrophonesZone) {
  ParseContext mic = factory();
  EXPECT_EQ(parse_command("clean here", mic).kind, IntentKind::NotUnderstood);
  mic.here_zone = 7;
  Intent here = parse_command("clean here urgently", mic);
  EXPECT_EQ(describe(here), "clean zones=7 priority=0");
  EXPECT_TRUE(here.here);
}

TEST(SpeechLanguage, TheWakePhraseIsStripped) {
  EXPECT_EQ(describe(parse("robo clean, clean next to the coffee roaster urgently")),
            "clean zones=2 priority=0");
  EXPECT_EQ(parse("robo clean").kind, IntentKind::NotUnderstood);
}

TEST(SpeechLanguage, AnythingElseChangesNothingAndSuggests) {
  for (const char* text : {"sing me a song", "", "   ", "clean", "clean the moon",
                           "the weather is nice today", "zone 99", "clean zone 99"}) {
    Intent i = parse(text);
    EXPECT_EQ(i.kind, IntentKind::NotUnderstood) << text;
    EXPECT_TRUE(i.zones.empty()) << text;
    EXPECT_FALSE(i.reason.empty()) << text;
  }
  Intent moon = parse("clean the oven moon hall and sing");
  EXPECT_EQ(moon.kind, IntentKind::NotUnderstood);
  Intent ov = parse("clean the ovens hal");  // fuzzy on "oven": zone 1
  EXPECT_EQ(describe(ov), "clean zones=1");
  EXPECT_EQ(describe(parse("clean the flower silos")), "clean zones=6");
  Intent bakery = parse("clean the bakery");
  EXPECT_EQ(bakery.kind, IntentKind::NotUnderstood);
  EXPECT_EQ(bakery.suggestions.size(), 3u);
  Intent zone99 = parse("clean zone 99");
  EXPECT_EQ(zone99.reason, "there is no zone 99");
  ASSERT_FALSE(zone99.suggestions.empty());
}

TEST(SpeechLanguage, AmbiguousWordsAskWhichZone) {
  Intent i = parse("clean the line");  // "Line 2" or "by the packing line"
  EXPECT_EQ(i.kind, IntentKind::NotUnderstood);
  EXPECT_EQ(i.suggestions.size(), 2u);
}

}  // namespace
}  // namespace roboclean::speech
