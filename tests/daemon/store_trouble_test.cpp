// SqliteStore under trouble: a COMMIT that fails is rolled back, a full database refuses writes
// with Errc::Offline (503) and changes nothing, a corrupt file is refused at open with a message
// that names it, and finished tasks are pruned after the retention.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "daemon/store/sqlite.hpp"
#include "daemon/store/store.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::store;
using ::testing::HasSubstr;

TimePoint at_ms(int64_t ms) {
  return TimePoint(Duration(ms));
}

TaskRecord stored_task(TaskId id, TaskState state = TaskState::Queued, int64_t finished_ms = 0) {
  TaskRecord r;
  r.task.id = id;
  r.task.zone = 2;
  r.task.deadline = at_ms(100'000 + id);
  r.task.priority = 2;
  r.task.origin = TaskOrigin::Operator;
  r.task.arrival = uint64_t(id);
  r.task.state = state;
  r.submitted = at_ms(1000 * id);
  if (finished_ms != 0) r.finished = at_ms(finished_ms);
  r.note = "operator 127.0.0.1";
  return r;
}

std::vector<TaskId> ids(Store& s) {
  TaskFilter f;
  f.limit = 1'000'000;
  std::vector<TaskId> out;
  auto tasks = s.tasks(f).value();
  for (const auto& t : tasks)
    out.push_back(t.task.id);
  return out;
}

TEST(StoreTrouble, AFailedCommitIsRolledBackAndTheNextWriteWorks) {
  roboclean::testing::TempDir dir;
  std::string path = dir / "state.db";
  auto s = open_sqlite_store(path);
  ASSERT_TRUE(s) << s.error().message;
  ASSERT_TRUE((*s)->save_task(stored_task(1), at_ms(1), Sync::Durable));
  // A second connection plants a deferred foreign key that task 2 violates: every statement of
  // the transaction succeeds and COMMIT fails (SQLITE_CONSTRAINT), leaving the transaction open
  // unless the store rolls it back.
  {
    auto other = Database::open(path);
    ASSERT_TRUE(other) << other.error().message;
    ASSERT_TRUE(other->exec(R"(
      CREATE TABLE trap_parent(id INTEGER PRIMARY KEY);
      CREATE TABLE trap(p INTEGER REFERENCES trap_parent(id) DEFERRABLE INITIALLY DEFERRED);
      CREATE TRIGGER trap_task AFTER INSERT ON tasks WHEN NEW.id = 2
        BEGIN INSERT INTO trap VALUES(999); END;)"));
  }
  auto failed = (*s)->save_task(stored_task(2), at_ms(2), Sync::Durable);
  ASSERT_FALSE(failed);
  EXPECT_THAT(failed.error().message, HasSubstr("FOREIGN KEY"));
  // Nothing of task 2 is visible, not even to this connection, and the store takes writes again.
  EXPECT_EQ((*s)->task(2).value(), std::nullopt);
  EXPECT_TRUE((*s)->history(2).value().empty());
  auto next = (*s)->save_task(stored_task(3), at_ms(3), Sync::Durable);
  ASSERT_TRUE(next) << next.error().message;
  EXPECT_EQ(ids(**s), (std::vector<TaskId>{1, 3}));
  s->reset();
  auto again = open_sqlite_store(path);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(ids(**again), (std::vector<TaskId>{1, 3}));
}

TEST(StoreTrouble, AFullDatabaseRefusesWritesAsOfflineAndKeepsWhatItHad) {
  roboclean::testing::TempDir dir;
  std::string path = dir / "state.db";
  {
    auto s = open_sqlite_store(path);  // creates the schema
    ASSERT_TRUE(s) << s.error().message;
  }
  // max_page_count is SQLite's own "disk full" (SQLITE_FULL), the stand-in for a full disk.
  auto s = open_sqlite_store(path, StoreOptions{.max_page_count = 16});
  ASSERT_TRUE(s) << s.error().message;
  TaskId id = 0;
  Result<void> last;
  while (id < 100'000) {
    TaskRecord t = stored_task(++id);
    t.note = std::string(2000, 'n');  // fills pages quickly
    last = (*s)->save_task(t, at_ms(id), Sync::Durable);
    if (!last) break;
  }
  ASSERT_FALSE(last) << "the database never filled";
  EXPECT_EQ(last.error().code, Errc::Offline) << last.error().message;
  EXPECT_THAT(last.error().message, HasSubstr("full"));
  // The refused task left nothing; every earlier one is there, and reads still work.
  EXPECT_EQ((*s)->task(id).value(), std::nullopt);
  EXPECT_TRUE((*s)->history(id).value().empty());
  EXPECT_EQ((*s)->max_task_id().value(), id - 1);
  EXPECT_EQ(ids(**s).size(), size_t(id - 1));
  // Zones are refused the same way once the last free space is gone.
  Result<void> put;
  for (ZoneId zid = 100; zid < 150 && put; ++zid)
    put = (*s)->put_zone(Zone{zid, std::string(3000, 'z'), {}, Rect{0, 0, 1, 1}});
  ASSERT_FALSE(put);
  EXPECT_EQ(put.error().code, Errc::Offline) << put.error().message;
  // Space comes back (the test drops its cap): writes work again.
  s->reset();
  auto roomy = open_sqlite_store(path);
  ASSERT_TRUE(roomy) << roomy.error().message;
  ASSERT_TRUE((*roomy)->save_task(stored_task(id), at_ms(id), Sync::Durable));
  EXPECT_EQ((*roomy)->max_task_id().value(), id);
}

// Overwrites `length` bytes at `offset` with a pattern, as a bad disk block or a stray write would.
void scribble(const std::string& path, off_t offset, size_t length) {
  int fd = ::open(path.c_str(), O_WRONLY);
  ASSERT_GE(fd, 0);
  std::string junk(length, '\0');
  for (size_t i = 0; i < length; ++i)
    junk[i] = char(0xA5 ^ (i * 37));
  ASSERT_EQ(::pwrite(fd, junk.data(), junk.size(), offset), ssize_t(junk.size()));
  ::close(fd);
}

// A database of a few hundred tasks (about 50 pages), checkpointed into the main file and closed.
std::string filled_database(const roboclean::testing::TempDir& dir) {
  std::string path = dir / "state.db";
  auto s = open_sqlite_store(path);
  EXPECT_TRUE(s) << s.error().message;
  for (TaskId id = 1; id <= 300; ++id) {
    TaskRecord t = stored_task(id);
    t.note = std::string(500, 'n');
    EXPECT_TRUE((*s)->save_task(t, at_ms(id), Sync::Normal));
  }
  s->reset();  // the last connection's close checkpoints the WAL into the file
  EXPECT_FALSE(std::filesystem::exists(path + "-wal"));
  return path;
}

TEST(StoreTrouble, ACorruptFileIsRefusedWithItsNameAndWhatToDo) {
  roboclean::testing::TempDir dir;
  std::string path = filled_database(dir);
  auto size = std::filesystem::file_size(path);
  ASSERT_GT(size, 16u * 4096);
  scribble(path, off_t(size / 2), 4096);
  auto s = open_sqlite_store(path);
  ASSERT_FALSE(s) << "a scribbled database was opened";
  EXPECT_EQ(s.error().code, Errc::Protocol) << s.error().message;
  EXPECT_THAT(s.error().message, HasSubstr(path + ": the database is corrupt"));
  EXPECT_THAT(s.error().message, HasSubstr("move " + path));
  EXPECT_THAT(s.error().message, HasSubstr(".recover"));
}

TEST(StoreTrouble, AFileThatIsNotADatabaseIsRefusedAsCorrupt) {
  roboclean::testing::TempDir dir;
  std::string path = filled_database(dir);
  scribble(path, 0, 100);  // the header
  auto s = open_sqlite_store(path);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Errc::Protocol) << s.error().message;
  EXPECT_THAT(s.error().message, HasSubstr(path + ": the database is corrupt"));
}

TEST(StoreTrouble, PrunesFinishedTasksOlderThanTheCutoffButNeverTheNewest) {
  auto s = make_memory_store();
  // 1..40 finished at 1000 * id; 41 running; 42 queued; 43 done long ago but the newest.
  for (TaskId id = 1; id <= 40; ++id) {
    TaskState state = id % 3 == 0   ? TaskState::Cancelled
                      : id % 5 == 0 ? TaskState::Failed
                                    : TaskState::Done;
    ASSERT_TRUE(
        s->save_task(stored_task(id), at_ms(id), Sync::Normal));  // a history of two entries
    ASSERT_TRUE(s->save_task(stored_task(id, state, 1000 * id), at_ms(1000 * id), Sync::Normal));
  }
  ASSERT_TRUE(s->save_task(stored_task(41, TaskState::Running), at_ms(41), Sync::Normal));
  ASSERT_TRUE(s->save_task(stored_task(42, TaskState::Queued), at_ms(42), Sync::Normal));
  ASSERT_TRUE(s->save_task(stored_task(43, TaskState::Done, 1), at_ms(1), Sync::Normal));
  auto pruned = s->prune_finished(at_ms(25'500));  // 1..25 finished before it
  ASSERT_TRUE(pruned) << pruned.error().message;
  EXPECT_EQ(*pruned, 25u);
  std::vector<TaskId> left;
  for (TaskId id = 26; id <= 43; ++id)
    left.push_back(id);
  EXPECT_EQ(ids(*s), left);
  EXPECT_TRUE(s->history(3).value().empty());
  EXPECT_EQ(s->history(26).value().size(), 2u);
  EXPECT_EQ(s->max_task_id().value(), 43);
  // Far in the future: every finished task but the newest goes; unfinished ones stay.
  EXPECT_EQ(s->prune_finished(at_ms(1'000'000'000)).value(), 15u);
  EXPECT_EQ(ids(*s), (std::vector<TaskId>{41, 42, 43}));
  EXPECT_EQ(s->prune_finished(at_ms(1'000'000'000)).value(), 0u);
}

}  // namespace
