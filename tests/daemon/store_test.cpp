// SqliteStore: tasks with history, zones, alerts, events, migrations, durability across reopen.
#include "daemon/store/store.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon/store/sqlite.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::store;

TimePoint at(int64_t ms) {
  return TimePoint(Duration(ms));
}

template <class F>
TaskFilter filter(F set) {
  TaskFilter f;
  set(f);
  return f;
}

TaskRecord task(TaskId id, ZoneId zone, TaskState state = TaskState::Queued) {
  TaskRecord r;
  r.task.id = id;
  r.task.zone = zone;
  r.task.deadline = at(100'000 + id);
  r.task.priority = 2;
  r.task.origin = TaskOrigin::Speech;
  r.task.arrival = uint64_t(id);
  r.task.state = state;
  r.submitted = at(1000 * id);
  r.note = "clean next to the coffee roaster";
  return r;
}

TEST(SqliteStore, TasksSurviveReopeningWithTheirHistory) {
  roboclean::testing::TempDir dir;
  std::string path = dir / "state.db";
  {
    auto s = open_sqlite_store(path);
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_TRUE((*s)->save_task(task(1, 2), at(10), Sync::Durable));
    ASSERT_TRUE((*s)->save_task(task(2, 3), at(11), Sync::Durable));
    TaskRecord running = task(1, 2, TaskState::Running);
    running.robot = 3;
    running.manager = 1;
    running.started = at(20);
    running.auctions = 1;
    ASSERT_TRUE((*s)->save_task(running, at(20), Sync::Durable));
    ASSERT_TRUE(
        (*s)->save_task(running, at(21), Sync::Durable));  // no change: no new history entry
    ASSERT_TRUE((*s)->save_task(task(3, 2, TaskState::Done), at(30), Sync::Durable));
  }
  auto s = open_sqlite_store(path);
  ASSERT_TRUE(s) << s.error().message;
  auto one = (*s)->task(1);
  ASSERT_TRUE(one && one->has_value());
  EXPECT_EQ((*one)->task.state, TaskState::Running);
  EXPECT_EQ((*one)->robot, 3);
  EXPECT_EQ((*one)->manager, 1);
  EXPECT_EQ((*one)->started, at(20));
  EXPECT_EQ((*one)->task.origin, TaskOrigin::Speech);
  EXPECT_EQ((*one)->task.deadline, at(100'001));
  EXPECT_EQ((*one)->note, "clean next to the coffee roaster");
  auto h = (*s)->history(1);
  ASSERT_TRUE(h);
  ASSERT_EQ(h->size(), 2u);
  EXPECT_EQ((*h)[1].state, TaskState::Running);
  EXPECT_EQ((*h)[1].robot, 3);
  auto open = (*s)->tasks(filter([](TaskFilter& f) { f.unfinished_only = true; }));
  ASSERT_TRUE(open);
  ASSERT_EQ(open->size(), 2u);
  EXPECT_EQ((*open)[0].task.id, 1);
  EXPECT_EQ((*open)[1].task.id, 2);
  EXPECT_EQ(*(*s)->max_task_id(), 3);
  auto zone2 = (*s)->tasks(filter([](TaskFilter& f) { f.zone = 2; }));
  ASSERT_TRUE(zone2);
  EXPECT_EQ(zone2->size(), 2u);
  auto done = (*s)->tasks(filter([](TaskFilter& f) { f.state = TaskState::Done; }));
  ASSERT_TRUE(done);
  ASSERT_EQ(done->size(), 1u);
  EXPECT_EQ(done->front().task.id, 3);
  EXPECT_EQ((*s)->tasks(filter([](TaskFilter& f) { f.robot = 3; }))->size(), 1u);
  EXPECT_EQ((*s)->tasks(filter([](TaskFilter& f) { f.origin = TaskOrigin::Operator; }))->size(),
            0u);
}

TEST(SqliteStore, UsesWalAndRecordsTheSchemaVersion) {
  roboclean::testing::TempDir dir;
  std::string path = dir / "state.db";
  ASSERT_TRUE(open_sqlite_store(path));
  auto db = Database::open(path);
  ASSERT_TRUE(db);
  Statement mode = db->prepare("PRAGMA journal_mode");
  ASSERT_TRUE(*mode.step());
  EXPECT_EQ(mode.text(0), "wal");
  Statement version = db->prepare("PRAGMA user_version");
  ASSERT_TRUE(*version.step());
  EXPECT_EQ(version.integer(0), kSchemaVersion);
}

TEST(SqliteStore, MigratesAnOlderSchemaAndRefusesANewerOne) {
  roboclean::testing::TempDir dir;
  std::string path = dir / "old.db";
  {
    auto db = Database::open(path);
    ASSERT_TRUE(db);
    // A version-1 database made by hand: only the v1 tasks table matters for this check.
    ASSERT_TRUE(
        db->exec("CREATE TABLE tasks(id INTEGER PRIMARY KEY, zone INTEGER NOT NULL, "
                 "deadline_ms INTEGER NOT NULL, priority INTEGER NOT NULL, origin TEXT NOT "
                 "NULL, arrival INTEGER NOT NULL, state TEXT NOT NULL, manager INTEGER, "
                 "robot INTEGER, submitted_ms INTEGER NOT NULL, started_ms INTEGER, "
                 "finished_ms INTEGER, auctions INTEGER NOT NULL DEFAULT 0, note TEXT NOT "
                 "NULL DEFAULT '');"
                 "CREATE TABLE task_history(id INTEGER PRIMARY KEY, task INTEGER, at_ms "
                 "INTEGER, state TEXT, robot INTEGER);"
                 "CREATE TABLE alerts(id INTEGER PRIMARY KEY, at_ms INTEGER, task INTEGER, "
                 "acknowledged_ms INTEGER);"
                 "INSERT INTO tasks VALUES(7, 2, 0, 1, 'operator', 1, 'queued', NULL, "
                 "NULL, 0, NULL, NULL, 0, '');"
                 "PRAGMA user_version = 1;"));
  }
  auto s = open_sqlite_store(path);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(*(*s)->max_task_id(), 7);
  s->reset();
  {
    auto db = Database::open(path);
    ASSERT_TRUE(db->exec("PRAGMA user_version = 99"));
  }
  auto newer = open_sqlite_store(path);
  ASSERT_FALSE(newer);
  EXPECT_THAT(newer.error().message, ::testing::HasSubstr("schema version 99 is newer"));
}

TEST(SqliteStore, ZonesAlertsAndEvents) {
  auto s = make_memory_store();
  ASSERT_TRUE(s);
  Zone z{20, "Dispatch", {"by the dispatch door"}, Rect{50, 30, 60, 40}};
  ASSERT_TRUE(s->put_zone(z));
  ASSERT_TRUE(s->remove_zone(4));
  auto changes = s->zone_changes();
  ASSERT_TRUE(changes);
  ASSERT_EQ(changes->added.size(), 1u);
  EXPECT_EQ(changes->added[0].aliases, z.aliases);
  EXPECT_EQ(changes->added[0].rect, z.rect);
  EXPECT_EQ(changes->removed, std::vector<ZoneId>{4});
  ASSERT_TRUE(s->remove_zone(20));
  EXPECT_TRUE(s->zone_changes()->added.empty());

  AllergenAlert a;
  a.at = at(5);
  a.sensor = "nir-1";
  a.allergen = "gluten";
  a.confidence = 0.93;
  a.zone = 2;
  a.task = 11;
  auto id = s->add_alert(a);
  ASSERT_TRUE(id);
  ASSERT_TRUE(s->add_alert(a));
  EXPECT_EQ(s->alerts(true, 10)->size(), 2u);
  EXPECT_TRUE(*s->acknowledge_alert(*id, at(9), "operator", "wiped down, retested"));
  EXPECT_FALSE(*s->acknowledge_alert(999, at(9), "operator", ""));
  auto open = s->alerts(true, 10);
  ASSERT_EQ(open->size(), 1u);
  auto all = s->alerts(false, 10);
  ASSERT_EQ(all->size(), 2u);
  EXPECT_EQ(all->back().acknowledged, at(9));
  EXPECT_EQ(all->back().zone, 2);
  EXPECT_DOUBLE_EQ(all->back().confidence, 0.93);

  ASSERT_TRUE(s->append_event(at(1), "task", R"({"id":1})"));
  ASSERT_TRUE(s->append_event(at(2), "robot", R"({"id":2})"));
  auto events = s->events(0, 10);
  ASSERT_EQ(events->size(), 2u);
  EXPECT_EQ(events->back().kind, "robot");
  EXPECT_EQ(s->events(events->front().id, 10)->size(), 1u);
}

TEST(SqliteStore, OutOfServiceMarksSurviveReopeningUntilCleared) {
  roboclean::testing::TempDir dir;
  std::string path = dir / "state.db";
  {
    auto s = open_sqlite_store(path);
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_TRUE((*s)->mark_out_of_service({3, "shift lead (127.0.0.1)", at(10)}));
    ASSERT_TRUE((*s)->mark_out_of_service({1, "maintenance (cli)", at(20)}));
    ASSERT_TRUE((*s)->mark_out_of_service({3, "night shift (cli)", at(30)}));  // replaces
  }
  auto s = open_sqlite_store(path);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(*(*s)->out_of_service(), (std::vector<OutOfServiceMark>{
                                         {1, "maintenance (cli)", at(20)},
                                         {3, "night shift (cli)", at(30)},
                                     }));
  ASSERT_TRUE((*s)->clear_out_of_service(1));
  ASSERT_TRUE((*s)->clear_out_of_service(2));  // not marked: nothing to clear
  EXPECT_EQ(*(*s)->out_of_service(),
            (std::vector<OutOfServiceMark>{{3, "night shift (cli)", at(30)}}));
}

TEST(SqliteStore, ReportsAnUnwritablePath) {
  auto s = open_sqlite_store("/nonexistent-dir/state.db");
  ASSERT_FALSE(s);
  EXPECT_THAT(s.error().message, ::testing::HasSubstr("/nonexistent-dir/state.db"));
}

}  // namespace

namespace {

// Time to contain (schema 7): an alert learns when its task began and when its zone was done,
// the first time each, and never a time before its own hit.
TEST(SqliteStore, AnAlertKeepsWhenItsTaskBeganAndWasDone) {
  roboclean::testing::TempDir dir;
  auto s = open_sqlite_store(dir / "state.db");
  ASSERT_TRUE(s) << s.error().message;
  TaskRecord t = task(7, 2);
  t.task.origin = TaskOrigin::Allergen;
  t.submitted = at(10'000);
  ASSERT_TRUE((*s)->save_task(t, at(10'000), Sync::Durable));
  AllergenAlert first;
  first.at = at(10'000);
  first.sensor = "nir-r1";
  first.allergen = "peanut_flour";
  first.zone = 2;
  first.task = 7;
  auto first_id = (*s)->add_alert(first);
  ASSERT_TRUE(first_id);
  EXPECT_FALSE((*(*s)->alert(*first_id))->contained) << "nothing began yet";

  t.task.state = TaskState::Running;
  t.started = at(40'000);
  ASSERT_TRUE((*s)->save_task(t, at(40'000), Sync::Durable));
  AllergenAlert later = first;  // a second hit while the robot is on its way
  later.at = at(55'000);
  auto later_id = (*s)->add_alert(later);
  ASSERT_TRUE(later_id);

  t.task.state = TaskState::Done;
  t.finished = at(400'000);
  ASSERT_TRUE((*s)->save_task(t, at(400'000), Sync::Durable));
  t.started = at(500'000);  // a later save changes nothing that was recorded
  ASSERT_TRUE((*s)->save_task(t, at(500'000), Sync::Durable));

  auto a = *(*s)->alert(*first_id);
  ASSERT_TRUE(a && a->contained && a->cleaned);
  EXPECT_EQ(*a->contained, at(40'000));
  EXPECT_EQ(*a->cleaned, at(400'000));
  auto b = *(*s)->alert(*later_id);
  ASSERT_TRUE(b && b->contained && b->cleaned);
  EXPECT_EQ(*b->contained, at(55'000)) << "contained at its own hit, not before it";
  EXPECT_EQ(*b->cleaned, at(400'000));
  auto listed = (*s)->alerts(false, 10);
  ASSERT_TRUE(listed);
  ASSERT_EQ(listed->size(), 2u);
  EXPECT_EQ(listed->back().contained, at(40'000));
}

}  // namespace
