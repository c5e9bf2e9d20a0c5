// The operator's handlers of issue 12 on the real fleet in virtual time: zones (POST creates,
// PUT replaces, DELETE refuses a zone in use), alerts with their spectrum and an acknowledgement
// note, and the hygiene record as JSON and CSV, paged; bad input is a 400 naming the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "base/caught.hpp"
#include "daemon/api/csv.hpp"
#include "tests/daemon/controller_fixture.hpp"

namespace {

using namespace roboclean;
using api::Controller;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

class OperatorApi : public ::testing::Test {
 protected:
  roboclean::testing::ControllerFleet f;
  json zones() { return f.json_of(f.call(&Controller::zones)); }
  json zone(int64_t id) {
    for (const auto& z : zones())
      if (z["id"] == id) return z;
    return nullptr;
  }
};

TEST_F(OperatorApi, ZonesAreCreatedReplacedAndDeletedWithErrorsThatNameTheField) {
  auto added = f.call(&Controller::add_zone, R"({"name": "Dock", "rect": [50, 30, 54, 33]})");
  ASSERT_EQ(added.status, 201) << added.body;
  const int64_t id = f.json_of(added)["id"];
  EXPECT_GT(id, 8);  // above the configured zones
  EXPECT_EQ(zone(id)["rect"], json({50, 30, 54, 33}));

  auto again = f.call(&Controller::add_zone, json{{"id", id}, {"rect", {1, 1, 2, 2}}}.dump());
  EXPECT_EQ(again.status, 409);
  EXPECT_THAT(again.body, HasSubstr("PUT /api/v1/zones/"));

  auto put =
      f.call(&Controller::update_zone,
             R"({"name": "Dock east", "aliases": ["by the dock"], "rect": [52, 30, 58, 34]})",
             std::to_string(id));
  ASSERT_EQ(put.status, 200) << put.body;
  EXPECT_EQ(zone(id)["name"], "Dock east");
  EXPECT_EQ(zone(id)["aliases"], json({"by the dock"}));
  EXPECT_EQ(zone(id)["rect"], json({52, 30, 58, 34}));
  // Stored as well: a restart keeps the change.
  auto changes = f.store->zone_changes();
  ASSERT_TRUE(changes);
  ASSERT_EQ(changes->added.size(), 1u);
  EXPECT_EQ(changes->added[0].rect, (Rect{52, 30, 58, 34}));

  struct Bad {
    std::string body, id, field;
    int status;
  };
  const Bad bad[] = {
      {R"({"rect": [0, 0, 100, 2]})", std::to_string(id), "outside", 400},
      {R"({"rect": [1, 2, 3]})", std::to_string(id), "rect:", 400},
      {R"({"name": 5, "rect": [52, 30, 58, 34]})", std::to_string(id), "name:", 400},
      {R"({"aliases": "x", "rect": [52, 30, 58, 34]})", std::to_string(id), "aliases:", 400},
      {R"({"id": 3, "rect": [52, 30, 58, 34]})", std::to_string(id), "id:", 400},
      {R"({"colour": "red", "rect": [52, 30, 58, 34]})", std::to_string(id), "colour:", 400},
      {R"([1])", std::to_string(id), "body:", 400},
      {json{{"name", std::string(1001, 'n')}, {"rect", {52, 30, 58, 34}}}.dump(),
       std::to_string(id), "name: at most 1000 bytes", 400},
      {R"({"rect": [1, 1, 2, 2]})", "999", "no zone 999", 404},
      {R"({"rect": [1, 1, 2, 2]})", "x", "id:", 400},
  };
  for (const Bad& b : bad) {
    auto r = f.call(&Controller::update_zone, b.body, b.id);
    EXPECT_EQ(r.status, b.status) << b.body;
    EXPECT_THAT(r.body, HasSubstr(b.field)) << b.body;
  }
  EXPECT_EQ(zone(id)["rect"], json({52, 30, 58, 34}));  // nothing bad was applied

  // A zone an unfinished task needs cannot go; the message says which task.
  auto task = f.call(&Controller::add_task, json{{"zone", id}}.dump());
  ASSERT_EQ(task.status, 201) << task.body;
  auto refused = f.call(&Controller::delete_zone, {}, std::to_string(id));
  EXPECT_EQ(refused.status, 409);
  EXPECT_THAT(refused.body, HasSubstr("task"));
  auto gone = f.call(&Controller::delete_zone, {}, "8");
  EXPECT_EQ(gone.status, 200) << gone.body;
  EXPECT_TRUE(zone(8).is_null());
}

// Whether urgent work may suspend a task: set when adding it, changed with PATCH at any time
// (no new auction for that alone), and a value that is not a boolean is refused by name.
TEST_F(OperatorApi, InterruptibleIsSetOnAddAndPatchAndRefusedWhenNotABoolean) {
  auto added = f.call(&Controller::add_task, R"({"zone": 8, "interruptible": false})");
  ASSERT_EQ(added.status, 201) << added.body;
  json t = json::parse(added.body);
  EXPECT_EQ(t["interruptible"], false);
  const std::string id = t["id"].dump();
  const int auctions = t["auctions"].get<int>();
  for (const char* bad : {R"({"interruptible": "no"})", R"({"interruptible": 0})"}) {
    auto r = f.call(&Controller::update_task, bad, id);
    EXPECT_EQ(r.status, 400) << bad;
    EXPECT_THAT(r.body, HasSubstr("interruptible")) << bad;
  }
  auto refused = f.call(&Controller::add_task, R"({"zone": 8, "interruptible": null})");
  EXPECT_EQ(refused.status, 400) << refused.body;
  auto changed = f.call(&Controller::update_task, R"({"interruptible": true})", id);
  ASSERT_EQ(changed.status, 200) << changed.body;
  json c = json::parse(changed.body);
  EXPECT_EQ(c["interruptible"], true);
  EXPECT_EQ(c["auctions"].get<int>(), auctions) << "no new auction for this alone";
  auto stored = f.call(&Controller::task, {}, id);
  EXPECT_EQ(json::parse(stored.body)["interruptible"], true) << "stored as changed";
}

constexpr const char* kEvidence =
    R"({"wavelengths_nm":[1550,1600,1650],"absorbance":[0.2,0.5,0.3],"label":"peanut_flour",)"
    R"("score":0.98,"distance":1.4,"distance_limit":3.2,"q_residual":0.02,"q_limit":0.05,)"
    R"("unknown":false})";

int64_t add_alert(roboclean::testing::ControllerFleet& f, std::string evidence,
                  std::optional<TaskId> task) {
  store::AllergenAlert a;
  a.at = f.executor.now();
  a.sensor = "nir-1";
  a.allergen = "peanut_flour";
  a.confidence = 0.98;
  a.robot = 1;
  a.zone = 2;
  a.task = task;
  a.evidence = std::move(evidence);
  return *f.store->add_alert(a);
}

TEST_F(OperatorApi, AnAlertShowsItsSpectrumAndIsAcknowledgedOnceWithANote) {
  const int64_t id = add_alert(f, kEvidence, std::nullopt);
  const int64_t bare = add_alert(f, "", std::nullopt);
  json list = f.json_of(f.call(&Controller::alerts));
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1]["has_spectrum"], true);
  EXPECT_FALSE(list[1].contains("spectrum"));  // the list stays small
  EXPECT_EQ(list[0]["has_spectrum"], false);
  json one = f.json_of(f.call(&Controller::alert, {}, std::to_string(id)));
  EXPECT_EQ(one["spectrum"]["absorbance"], json({0.2, 0.5, 0.3}));
  EXPECT_EQ(one["spectrum"]["distance_limit"], 3.2);
  EXPECT_TRUE(
      f.json_of(f.call(&Controller::alert, {}, std::to_string(bare)))["spectrum"].is_null());
  EXPECT_EQ(f.call(&Controller::alert, {}, "77").status, 404);

  const std::string too_long(1001, 'x');
  const std::pair<std::string, std::string> bad[] = {
      {json{{"note", too_long}}.dump(), "note: at most 1000 characters"},
      {R"({"note": 12})", "note: must be a string"},
      {R"({"note": "a\u0007b"})", "note: control characters"},
      {R"({"by": "me"})", "by: unknown field"},
      {R"("note")", "body:"},
  };
  for (const auto& [body, message] : bad) {
    auto r = f.call(&Controller::acknowledge_alert, body, std::to_string(id));
    EXPECT_EQ(r.status, 400) << body;
    EXPECT_THAT(r.body, HasSubstr(message)) << body;
  }
  // 1000 characters of two bytes each are within the bound: it counts characters, not bytes.
  std::string umlauts;
  for (int i = 0; i < 1000; ++i)
    umlauts += "\xc3\xa4";
  auto ack = f.call(&Controller::acknowledge_alert, json{{"note", umlauts}}.dump(),
                    std::to_string(bare), {}, "192.0.2.9");
  EXPECT_EQ(ack.status, 200) << ack.body;

  ack = f.call(&Controller::acknowledge_alert, R"({"note": "wiped, swab negative"})",
               std::to_string(id), {}, "192.0.2.8");
  ASSERT_EQ(ack.status, 200) << ack.body;
  json done = f.json_of(ack)["alert"];
  EXPECT_EQ(done["acknowledged_by"], "192.0.2.8");
  EXPECT_EQ(done["acknowledged_note"], "wiped, swab negative");
  EXPECT_FALSE(done["acknowledged"].is_null());
  auto twice = f.call(&Controller::acknowledge_alert, R"({"note": "again"})", std::to_string(id));
  EXPECT_EQ(twice.status, 409);
  EXPECT_THAT(twice.body, HasSubstr("already acknowledged by 192.0.2.8"));
  EXPECT_EQ(f.json_of(f.call(&Controller::alert, {}, std::to_string(id)))["acknowledged_note"],
            "wiped, swab negative");
  // An empty body still acknowledges (older clients), without a note.
  const int64_t third = add_alert(f, "", std::nullopt);
  EXPECT_EQ(f.call(&Controller::acknowledge_alert, "", std::to_string(third)).status, 200);
}

TEST(RecordCsv, QuotesAsRfc4180AndDefusesFormulas) {
  EXPECT_EQ(api::csv_field("plain"), "plain");
  EXPECT_EQ(api::csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(api::csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(api::csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(api::csv_field("=HYPERLINK(\"http://x\")"), "\"'=HYPERLINK(\"\"http://x\"\")\"");
  for (const char* risky : {"+1", "-1+2", "@SUM(A1)", "\tx", "\rx"})
    EXPECT_THAT(api::csv_field(risky), ::testing::AnyOf(StartsWith("'"), StartsWith("\"'")))
        << risky;
  EXPECT_EQ(api::csv_row({"a", "", "b c"}), "a,,b c\r\n");
}

TEST_F(OperatorApi, TheRecordHoldsAFinishedTaskAndAnAcknowledgedAlertAsJsonAndCsv) {
  auto t = f.call(&Controller::add_task, R"({"zone": 8, "note": "=cmd|' /C calc'!A0"})");
  ASSERT_EQ(t.status, 201) << t.body;
  const int64_t task = f.json_of(t)["id"];
  for (int i = 0; i < 600 && f.store->task(task).value()->task.state != TaskState::Done; ++i)
    f.executor.run_for(std::chrono::seconds(10));
  ASSERT_EQ(f.store->task(task).value()->task.state, TaskState::Done);
  // The zone changes after the task: the record keeps the rectangle it was cleaned as.
  json before = zone(8);
  ASSERT_EQ(f.call(&Controller::update_zone, R"({"name": "Renamed", "rect": [1, 31, 3, 33]})", "8")
                .status,
            200);
  const int64_t alert = add_alert(f, kEvidence, task);
  ASSERT_EQ(f.call(&Controller::acknowledge_alert, R"({"note": "cleaned, retested, ok"})",
                   std::to_string(alert), {}, "192.0.2.8")
                .status,
            200);

  auto reply = f.call(&Controller::record);
  ASSERT_EQ(reply.status, 200) << reply.body;
  json rec = f.json_of(reply);
  ASSERT_EQ(rec["records"].size(), 2u) << rec.dump(2);
  const json& tj = rec["records"][0];
  EXPECT_EQ(tj["record"], "task");
  EXPECT_EQ(tj["id"], task);
  EXPECT_EQ(tj["outcome"], "done");
  EXPECT_EQ(tj["requested_by"], "10.0.0.7");
  EXPECT_EQ(tj["origin"], "operator");
  EXPECT_EQ(tj["zone"]["name"], before["name"]);
  EXPECT_EQ(tj["zone"]["rect"], before["rect"]);
  EXPECT_FALSE(tj["robot"].is_null());
  EXPECT_FALSE(tj["started"].is_null());
  EXPECT_FALSE(tj["finished"].is_null());
  EXPECT_GE(tj["history"].size(), 3u);
  const json& aj = rec["records"][1];
  EXPECT_EQ(aj["record"], "alert");
  EXPECT_EQ(aj["task"], task);
  EXPECT_EQ(aj["acknowledged_by"], "192.0.2.8");
  EXPECT_EQ(aj["acknowledged_note"], "cleaned, retested, ok");
  EXPECT_EQ(aj["spectrum"]["q_limit"], 0.05);
  EXPECT_TRUE(rec["next"].is_null());

  auto csv = f.call(&Controller::record, {}, {}, {{"format", "csv"}});
  ASSERT_EQ(csv.status, 200);
  EXPECT_THAT(csv.content_type, HasSubstr("text/csv"));
  EXPECT_THAT(csv.body, StartsWith("record,id,time,zone,zone_name,zone_rect,robot,outcome"));
  EXPECT_THAT(csv.body, HasSubstr("\r\ntask," + std::to_string(task) + ","));
  EXPECT_THAT(csv.body, HasSubstr(",done,operator,10.0.0.7,'=cmd|' /C calc'!A0,"));
  // The hit came as its task ended: contained and cleaned at once (time to contain 0 s).
  EXPECT_THAT(csv.body,
              HasSubstr("192.0.2.8,\"cleaned, retested, ok\",1.4,3.2,0.02,0.05,0.0,0.0\r\n"));
  EXPECT_THAT(csv.body, HasSubstr(",q_limit,time_to_contain_s,time_to_clean_s\r\n"));

  // Pages: one record each, the next page named in the Link header.
  auto page = f.call(&Controller::record, {}, {}, {{"limit", "1"}, {"format", "csv"}});
  ASSERT_EQ(page.status, 200);
  ASSERT_EQ(page.headers.size(), 2u);
  EXPECT_EQ(page.headers[1].first, "Link");
  // The page is full of tasks and none is left: the alerts come next.
  EXPECT_THAT(page.headers[1].second, HasSubstr("after=alert:0>"));
  auto second = f.call(&Controller::record, {}, {}, {{"limit", "1"}, {"after", "alert:0"}});
  json p2 = f.json_of(second);
  ASSERT_EQ(p2["records"].size(), 1u);
  EXPECT_EQ(p2["records"][0]["record"], "alert");
  EXPECT_TRUE(p2["next"].is_null());

  // An empty window, and bad parameters, each naming itself.
  json old = f.json_of(f.call(&Controller::record, {}, {},
                              {{"from", "2020-01-01"}, {"to", "2020-01-02T00:00:00Z"}}));
  EXPECT_TRUE(old["records"].empty());
  const std::pair<std::multimap<std::string, std::string>, std::string> bad[] = {
      {{{"from", "yesterday"}}, "from:"},
      {{{"to", "2024-05-01T00:00:00+02:00"}}, "to:"},
      {{{"format", "xlsx"}}, "format:"},
      {{{"limit", "0"}}, "limit:"},
      {{{"after", "7"}}, "after:"},
      {{{"zone", "2"}}, "zone: unknown parameter"},
      {{{"from", "2024-05-02"}, {"to", "2024-05-01"}}, "from: must be before to"},
  };
  for (const auto& [query, message] : bad) {
    auto r = f.call(&Controller::record, {}, {}, query);
    EXPECT_EQ(r.status, 400) << message;
    EXPECT_THAT(r.body, HasSubstr(message));
  }
}

TEST_F(OperatorApi, StatusAndMetricsShowTheVoiceCountsOnlyWithAVoice) {
  json off = f.json_of(f.call(&Controller::status));
  EXPECT_EQ(off["voice"], json({{"enabled", false}}));
  EXPECT_THAT(f.call(&Controller::metrics).body, Not(HasSubstr("roboclean_voice_")));

  api::VoiceCounts counts{7, 5, 2, 3, 1};
  f.info.voice = [&counts] { return counts; };
  json on = f.json_of(f.call(&Controller::status));
  EXPECT_EQ(on["voice"], json({{"enabled", true},
                               {"utterances", 7},
                               {"woken", 5},
                               {"asked_again", 2},
                               {"carried_out", 3},
                               {"failures", 1}}));
  counts.carried_out = 4;  // read at each request
  std::string metrics = f.call(&Controller::metrics).body;
  EXPECT_THAT(metrics, HasSubstr("\nroboclean_voice_utterances_total 7\n"));
  EXPECT_THAT(metrics, HasSubstr("\nroboclean_voice_woken_total 5\n"));
  EXPECT_THAT(metrics, HasSubstr("\nroboclean_voice_asked_again_total 2\n"));
  EXPECT_THAT(metrics, HasSubstr("\nroboclean_voice_commands_total 4\n"));
  EXPECT_THAT(metrics, HasSubstr("\nroboclean_voice_failures_total 1\n"));
  EXPECT_THAT(metrics, HasSubstr("# TYPE roboclean_voice_commands_total counter\n"));
}

TEST_F(OperatorApi, StatusAndMetricsCountTheJobsThatThrewPerComponent) {
  const uint64_t before = caught_counts()["nir_station"];
  count_caught("nir_station");  // what the sensor station's barrier does with a throw
  json status = f.json_of(f.call(&Controller::status));
  EXPECT_EQ(status["caught_exceptions"]["nir_station"], before + 1);
  for (const char* c : {"agents", "api", "neato", "valetudo", "voice"})
    EXPECT_TRUE(status["caught_exceptions"].contains(c)) << c;  // at 0 when nothing threw
  std::string metrics = f.call(&Controller::metrics).body;
  EXPECT_THAT(metrics, HasSubstr("# TYPE roboclean_caught_exceptions_total counter\n"));
  EXPECT_THAT(metrics, HasSubstr("\nroboclean_caught_exceptions_total{component=\"nir_station\"} " +
                                 std::to_string(before + 1) + "\n"));
  EXPECT_THAT(metrics, HasSubstr("roboclean_caught_exceptions_total{component=\"neato\"} "));
}

}  // namespace
