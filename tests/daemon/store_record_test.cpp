// Schema 3: a version-2 database keeps its data; acknowledgement notes, alert evidence and task
// requesters are stored; the hygiene record reads time windows a page at a time. Schema 4: the
// robot a task was asked of is stored, and a version-3 database gains it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon/store/sqlite.hpp"
#include "daemon/store/store.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::store;

TimePoint ms_at(int64_t ms) {
  return TimePoint(Duration(ms));
}

// The schema as robocleand 2 left it (migrations 1 and 2, verbatim), with a task, its history,
// a zone change and an acknowledged alert.
constexpr const char* kVersion2 = R"(
  CREATE TABLE tasks(
    id INTEGER PRIMARY KEY, zone INTEGER NOT NULL, deadline_ms INTEGER NOT NULL,
    priority INTEGER NOT NULL, origin TEXT NOT NULL, arrival INTEGER NOT NULL,
    state TEXT NOT NULL, manager INTEGER, robot INTEGER, submitted_ms INTEGER NOT NULL,
    started_ms INTEGER, finished_ms INTEGER, auctions INTEGER NOT NULL DEFAULT 0,
    note TEXT NOT NULL DEFAULT '');
  CREATE INDEX tasks_state ON tasks(state);
  CREATE TABLE task_history(
    id INTEGER PRIMARY KEY, task INTEGER NOT NULL REFERENCES tasks(id),
    at_ms INTEGER NOT NULL, state TEXT NOT NULL, robot INTEGER);
  CREATE TABLE zones(
    id INTEGER PRIMARY KEY, name TEXT NOT NULL, aliases TEXT NOT NULL,
    x0 INTEGER NOT NULL, y0 INTEGER NOT NULL, x1 INTEGER NOT NULL, y1 INTEGER NOT NULL,
    removed INTEGER NOT NULL DEFAULT 0);
  CREATE TABLE alerts(
    id INTEGER PRIMARY KEY, at_ms INTEGER NOT NULL, sensor TEXT NOT NULL,
    allergen TEXT NOT NULL, confidence REAL NOT NULL, robot INTEGER, zone INTEGER,
    task INTEGER, acknowledged_ms INTEGER, acknowledged_by TEXT NOT NULL DEFAULT '');
  CREATE TABLE events(
    id INTEGER PRIMARY KEY, at_ms INTEGER NOT NULL, kind TEXT NOT NULL, data TEXT NOT NULL);
  CREATE INDEX task_history_task ON task_history(task);
  CREATE INDEX alerts_open ON alerts(acknowledged_ms);
  INSERT INTO tasks VALUES(4, 2, 90000, 1, 'operator', 1, 'done', 1, 1, 1000, 2000, 3000, 1,
                           'operator 127.0.0.1');
  INSERT INTO task_history(task, at_ms, state, robot) VALUES(4, 1000, 'queued', NULL),
                                                            (4, 3000, 'done', 1);
  INSERT INTO zones VALUES(40, 'Dock', '["by the dock"]', 50, 30, 60, 40, 0);
  INSERT INTO alerts VALUES(1, 1500, 'nir-1', 'peanut_flour', 0.97, 1, 2, 4, 2500, 'unix-socket');
  INSERT INTO alerts VALUES(2, 1600, 'nir-1', 'peanut_flour', 0.91, 1, 2, NULL, NULL, '');
  PRAGMA user_version = 2;)";

TEST(StoreSchema3, AVersion2DatabaseKeepsItsDataAndGainsNotesEvidenceAndRequesters) {
  roboclean::testing::TempDir dir;
  std::string path = dir / "v2.db";
  {
    auto db = Database::open(path);
    ASSERT_TRUE(db);
    ASSERT_TRUE(db->exec(kVersion2));
  }
  auto s = open_sqlite_store(path);
  ASSERT_TRUE(s) << s.error().message;
  Store& store = **s;
  auto task = store.task(4);
  ASSERT_TRUE(task && task->has_value());
  EXPECT_EQ((*task)->task.state, TaskState::Done);
  EXPECT_EQ((*task)->note, "operator 127.0.0.1");
  EXPECT_EQ(store.history(4)->size(), 2u);
  ASSERT_EQ(store.zone_changes()->added.size(), 1u);
  EXPECT_EQ(store.zone_changes()->added[0].aliases, std::vector<std::string>{"by the dock"});

  auto old = store.alert(1);
  ASSERT_TRUE(old && old->has_value());
  EXPECT_EQ((*old)->acknowledged_by, "unix-socket");
  EXPECT_EQ((*old)->acknowledged, ms_at(2500));
  EXPECT_EQ((*old)->acknowledged_note, "");  // acknowledged before notes existed
  EXPECT_FALSE((*old)->has_evidence);

  // The new columns work on the migrated file: a note on the open alert, and the first
  // acknowledgement (with its note) stays.
  ASSERT_TRUE(*store.acknowledge_alert(2, ms_at(5000), "127.0.0.1", "swabbed: clean"));
  ASSERT_TRUE(*store.acknowledge_alert(2, ms_at(6000), "someone-else", "overwritten?"));
  auto acked = store.alert(2);
  EXPECT_EQ((*acked)->acknowledged_note, "swabbed: clean");
  EXPECT_EQ((*acked)->acknowledged_by, "127.0.0.1");
  EXPECT_EQ((*acked)->acknowledged, ms_at(5000));

  // The old task is in the record without a requester (none was kept before schema 3).
  auto record = store.record_tasks({ms_at(0), ms_at(10'000), 0, 10});
  ASSERT_TRUE(record) << record.error().message;
  ASSERT_EQ(record->size(), 1u);
  EXPECT_EQ((*record)[0].request.client, "");
  EXPECT_FALSE((*record)[0].request.zone);
  s->reset();

  auto db = Database::open(path);
  Statement version = db->prepare("PRAGMA user_version");
  ASSERT_TRUE(*version.step());
  EXPECT_EQ(version.integer(0), kSchemaVersion);
}

TaskRecord submitted_at(TaskId id, int64_t ms) {
  TaskRecord r;
  r.task.id = id;
  r.task.zone = 2;
  r.task.deadline = ms_at(ms + 60'000);
  r.task.state = TaskState::Queued;
  r.submitted = ms_at(ms);
  return r;
}

TEST(StoreSchema3, TheRecordReadsAWindowAPageAtATimeWithRequestersAndEvidence) {
  auto s = make_memory_store();
  ASSERT_TRUE(s);
  for (TaskId id = 1; id <= 7; ++id) {
    ASSERT_TRUE(s->save_task(submitted_at(id, int64_t(id) * 1000), ms_at(0), Sync::Normal));
    ASSERT_TRUE(s->save_task_request(
        id, {id % 2 ? "127.0.0.1" : "", Zone{2, "Line 2", {}, Rect{1, 2, 3, 4}}}));
  }
  // Window [2000, 6000): tasks 2..5, read two at a time by id.
  RecordWindow w{ms_at(2000), ms_at(6000), 0, 2};
  auto first = s->record_tasks(w);
  ASSERT_EQ(first->size(), 2u);
  EXPECT_EQ((*first)[0].task.task.id, 2);
  EXPECT_EQ((*first)[1].task.task.id, 3);
  EXPECT_EQ((*first)[1].request.client, "127.0.0.1");
  ASSERT_TRUE((*first)[1].request.zone);
  EXPECT_EQ((*first)[1].request.zone->name, "Line 2");
  EXPECT_EQ((*first)[1].request.zone->rect, (Rect{1, 2, 3, 4}));
  w.after = 3;
  auto second = s->record_tasks(w);
  ASSERT_EQ(second->size(), 2u);
  EXPECT_EQ((*second)[1].task.task.id, 5);
  w.after = 5;
  EXPECT_TRUE(s->record_tasks(w)->empty());

  AllergenAlert a;
  a.sensor = "nir-1";
  a.allergen = "peanut_flour";
  a.evidence = R"({"distance":1.5,"distance_limit":4})";
  for (int64_t t : {1000, 2500, 3000}) {
    a.at = ms_at(t);
    ASSERT_TRUE(s->add_alert(a));
  }
  auto alerts = s->record_alerts({ms_at(2000), ms_at(6000), 0, 10});
  ASSERT_EQ(alerts->size(), 2u);
  EXPECT_EQ((*alerts)[0].at, ms_at(2500));
  EXPECT_EQ((*alerts)[0].evidence, a.evidence);
  EXPECT_TRUE((*alerts)[0].has_evidence);
  // The list leaves the evidence out, but says it is there.
  auto listed = s->alerts(false, 10);
  ASSERT_EQ(listed->size(), 3u);
  EXPECT_TRUE(listed->front().evidence.empty());
  EXPECT_TRUE(listed->front().has_evidence);
}

TEST(StoreSchema4, TheRequestedRobotIsStoredAndReadBackOrNone) {
  auto s = make_memory_store();
  ASSERT_TRUE(s);
  TaskRecord asked = submitted_at(1, 1000);
  asked.requested = 2;  // "robot 2, clean line 2"
  ASSERT_TRUE(s->save_task(asked, ms_at(1000), Sync::Normal));
  ASSERT_TRUE(s->save_task(submitted_at(2, 2000), ms_at(2000), Sync::Normal));
  EXPECT_EQ((*s->task(1))->requested, RobotId{2});
  EXPECT_EQ((*s->task(2))->requested, std::nullopt);
  TaskFilter open;
  open.unfinished_only = true;
  auto tasks = s->tasks(open);
  ASSERT_TRUE(tasks && tasks->size() == 2u);
  for (const TaskRecord& t : *tasks)
    EXPECT_EQ(t.requested, t.task.id == 1 ? std::optional<RobotId>(2) : std::nullopt);
  // The record's join reads its own columns after the task's.
  ASSERT_TRUE(s->save_task_request(1, {"127.0.0.1", Zone{2, "Line 2", {}, Rect{1, 2, 3, 4}}}));
  auto record = s->record_tasks({ms_at(0), ms_at(10'000), 0, 10});
  ASSERT_TRUE(record && record->size() == 2u);
  EXPECT_EQ((*record)[0].task.requested, RobotId{2});
  EXPECT_EQ((*record)[0].request.client, "127.0.0.1");
  ASSERT_TRUE((*record)[0].request.zone);
  EXPECT_EQ((*record)[0].request.zone->rect, (Rect{1, 2, 3, 4}));
}

TEST(StoreSchema4, AVersion3DatabaseKeepsItsTasksAndGainsTheRequestedRobot) {
  roboclean::testing::TempDir dir;
  std::string path = dir / "v3.db";
  {
    auto db = Database::open(path);
    ASSERT_TRUE(db);
    ASSERT_TRUE(db->exec(kVersion2));
    // Migration 3 verbatim, and an open task as robocleand 3 stored it.
    ASSERT_TRUE(db->exec(R"(
      BEGIN;
      ALTER TABLE alerts ADD COLUMN acknowledged_note TEXT NOT NULL DEFAULT '';
      ALTER TABLE alerts ADD COLUMN evidence TEXT NOT NULL DEFAULT '';
      CREATE TABLE task_requests(
        task INTEGER PRIMARY KEY, client TEXT NOT NULL DEFAULT '', zone_name TEXT,
        x0 INTEGER, y0 INTEGER, x1 INTEGER, y1 INTEGER);
      CREATE INDEX tasks_submitted ON tasks(submitted_ms);
      CREATE INDEX alerts_at ON alerts(at_ms);
      INSERT INTO tasks VALUES(5, 3, 95000, 0, 'speech', 2, 'queued', NULL, NULL, 4000, NULL,
                               NULL, 0, 'robot 2 clean line 3');
      INSERT INTO task_requests VALUES(5, 'mic:roaster', 'Line 3', 1, 2, 3, 4);
      PRAGMA user_version = 3;
      COMMIT;)"));
  }
  {
    auto s = open_sqlite_store(path);
    ASSERT_TRUE(s) << s.error().message;
    auto old = (*s)->task(5);
    ASSERT_TRUE(old && old->has_value());
    EXPECT_EQ((*old)->note, "robot 2 clean line 3");
    EXPECT_EQ((*old)->requested, std::nullopt);  // not kept before schema 4
    auto record = (*s)->record_tasks({ms_at(0), ms_at(10'000), 0, 10});
    ASSERT_TRUE(record && record->size() == 2u);
    EXPECT_EQ((*record)[1].request.client, "mic:roaster");
    TaskRecord again = **old;
    again.requested = 2;
    ASSERT_TRUE((*s)->save_task(again, ms_at(5000), Sync::Durable));
  }
  auto s = open_sqlite_store(path);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ((*(*s)->task(5))->requested, RobotId{2});
  s->reset();
  auto db = Database::open(path);
  Statement version = db->prepare("PRAGMA user_version");
  ASSERT_TRUE(*version.step());
  EXPECT_EQ(version.integer(0), kSchemaVersion);
}

}  // namespace
