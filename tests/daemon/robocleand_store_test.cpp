// The real robocleand and its database: a corrupt file stops it with its own exit code (65, which
// the unit does not restart on) and a message naming the file and what to do; finished tasks past
// the retention are pruned at start; a robot taken out of service stays out across a restart.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "daemon/config/exit_codes.hpp"
#include "daemon/store/store.hpp"
#include "tests/support/daemon_process.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace roboclean;
using namespace roboclean::testing;
using namespace std::chrono_literals;

std::string config_text(const TempDir& dir, const std::string& extra = "") {
  return "config_version = 1\n[backend.simulator]\nmap = \"" + source_path("config/factory.map") +
         "\"\nstep_period = \"20ms\"\n[factory]\nzones_file = \"" +
         source_path("config/factory.zones.toml") +
         "\"\n[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" + (dir / "api.sock") +
         "\"\n[paths]\nstate_dir = \"" + (dir / "state") + "\"\n" + extra;
}

TimePoint wall_now() {
  return TimePoint(
      std::chrono::duration_cast<Duration>(std::chrono::system_clock::now().time_since_epoch()));
}

TaskRecord finished_task(TaskId id, TimePoint finished) {
  TaskRecord r;
  r.task.id = id;
  r.task.zone = 2;
  r.task.deadline = finished;
  r.task.origin = TaskOrigin::Schedule;
  r.task.arrival = uint64_t(id);
  r.task.state = TaskState::Done;
  r.submitted = finished - 1h;
  r.started = finished - 30min;
  r.finished = finished;
  r.robot = 1;
  r.note = "schedule 06:00";
  return r;
}

TEST(RobocleandStore, ACorruptDatabaseStopsItWithExitCode65AndWhatToDo) {
  TempDir dir;
  std::string db = dir / "state/roboclean.db";
  std::filesystem::create_directories(dir / "state");
  {
    auto s = store::open_sqlite_store(db);
    ASSERT_TRUE(s) << s.error().message;
    for (TaskId id = 1; id <= 300; ++id) {
      TaskRecord t = finished_task(id, wall_now());
      t.note = std::string(500, 'n');
      ASSERT_TRUE((*s)->save_task(t, wall_now(), store::Sync::Normal));
    }
  }
  ASSERT_FALSE(std::filesystem::exists(db + "-wal"));
  auto size = std::filesystem::file_size(db);
  int fd = ::open(db.c_str(), O_WRONLY);
  ASSERT_GE(fd, 0);
  std::string junk(4096, '\x5a');
  ASSERT_EQ(::pwrite(fd, junk.data(), junk.size(), off_t(size / 2)), ssize_t(junk.size()));
  ::close(fd);

  DaemonProcess daemon(dir.write("roboclean.toml", config_text(dir)), dir.path());
  daemon.start();
  EXPECT_EQ(daemon.wait(), config::kExitDataCorrupt) << daemon.output();
  EXPECT_EQ(config::kExitDataCorrupt, 65);  // the unit's RestartPreventExitStatus= lists it
  std::string out = daemon.output();
  EXPECT_THAT(out, HasSubstr(db + ": the database is corrupt"));
  EXPECT_THAT(out, HasSubstr("will not start on it"));
  EXPECT_THAT(out, HasSubstr("move " + db + " and its -wal and -shm files aside"));
  EXPECT_THAT(out, HasSubstr("restore them from a backup"));
  EXPECT_THAT(daemon.notify().wait_for("STATUS=failed to start", 2s),
              HasSubstr("the database is corrupt"));
  // It did not touch the file: the damage is still there for an operator to look at.
  EXPECT_EQ(std::filesystem::file_size(db), size);
}

TEST(RobocleandStore, FinishedTasksPastTheRetentionArePrunedAtStart) {
  TempDir dir;
  std::string db = dir / "state/roboclean.db";
  std::filesystem::create_directories(dir / "state");
  constexpr int kOld = 2000, kRecent = 20;
  {
    auto s = store::open_sqlite_store(db);
    ASSERT_TRUE(s) << s.error().message;
    TimePoint long_ago = wall_now() - std::chrono::hours(24 * 800);  // past the default 730 days
    for (TaskId id = 1; id <= kOld; ++id)
      ASSERT_TRUE((*s)->save_task(finished_task(id, long_ago + std::chrono::minutes(id)), long_ago,
                                  store::Sync::Normal));
    for (TaskId id = kOld + 1; id <= kOld + kRecent; ++id)
      ASSERT_TRUE(
          (*s)->save_task(finished_task(id, wall_now() - 24h), wall_now(), store::Sync::Normal));
  }
  DaemonProcess daemon(dir.write("roboclean.toml", config_text(dir)), dir.path());
  ASSERT_THAT(daemon.start_ready(10s), HasSubstr("READY=1")) << daemon.output();
  EXPECT_THAT(daemon.output(), HasSubstr(std::to_string(kOld) +
                                         " finished tasks pruned from the store (retention 730d)"));
  auto r = unix_client(dir / "api.sock")->Get("/api/v1/tasks?limit=1000");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "no reply");
  json tasks = json::parse(r->body);
  ASSERT_TRUE(tasks.is_array()) << r->body;
  EXPECT_EQ(tasks.size(), size_t(kRecent));
  EXPECT_EQ(tasks.front()["id"], kOld + 1);
  daemon.kill(SIGTERM);
  EXPECT_EQ(daemon.wait(), 0) << daemon.output();

  // A shorter retention from the config takes the recent ones too, but the newest stays.
  DaemonProcess again(
      dir.write("roboclean.toml", config_text(dir, "[store]\nretention = \"1d\"\n")), dir.path());
  ASSERT_THAT(again.start_ready(10s), HasSubstr("READY=1")) << again.output();
  EXPECT_THAT(again.output(), HasSubstr(std::to_string(kRecent - 1) +
                                        " finished tasks pruned from the store (retention 1d)"));
  again.kill(SIGTERM);
  EXPECT_EQ(again.wait(), 0) << again.output();
}

json robot_view(const std::string& socket, int robot) {
  auto r = unix_client(socket)->Get("/api/v1/robots/" + std::to_string(robot));
  return r && r->status == 200 ? json::parse(r->body) : json();
}

TEST(RobocleandStore, ARobotTakenOutOfServiceStaysOutAcrossARestart) {
  TempDir dir;
  std::string config = dir.write("roboclean.toml", config_text(dir));
  std::string socket = dir / "api.sock";
  auto command = [&](const char* name, int robot = 2, const char* by = "maintenance") {
    auto r =
        unix_client(socket)->Post("/api/v1/robots/" + std::to_string(robot) + "/commands",
                                  {{"Authorization", "Bearer " + api_token(dir / "state")}},
                                  json{{"command", name}, {"by", by}}.dump(), "application/json");
    if (r && r->status != 200) ADD_FAILURE() << name << ": " << r->body;
    return r ? r->status : -1;
  };
  auto stop = [](DaemonProcess& daemon) {
    daemon.kill(SIGTERM);
    EXPECT_EQ(daemon.wait(), 0) << daemon.output();
  };
  {
    DaemonProcess daemon(config, dir.path());
    ASSERT_THAT(daemon.start_ready(10s), HasSubstr("READY=1")) << daemon.output();
    ASSERT_EQ(command("out_of_service"), 200) << daemon.output();
    EXPECT_EQ(robot_view(socket, 2)["in_service"], false);
    // A name with a line break must not forge a line in the journal at the next start.
    ASSERT_EQ(command("out_of_service", 3, "night\nshift"), 200) << daemon.output();
    stop(daemon);
  }
  {
    DaemonProcess daemon(config, dir.path());
    ASSERT_THAT(daemon.start_ready(10s), HasSubstr("READY=1")) << daemon.output();
    EXPECT_THAT(daemon.output(), HasSubstr("robot 2 stays out of service, as maintenance ("));
    EXPECT_THAT(daemon.output(), HasSubstr("2 robots kept out of service"));
    EXPECT_THAT(daemon.output(), HasSubstr("robot 3 stays out of service, as night\\x0Ashift ("));
    EXPECT_THAT(daemon.output(), Not(HasSubstr("night\nshift")));
    EXPECT_EQ(robot_view(socket, 2)["in_service"], false);
    EXPECT_EQ(robot_view(socket, 1)["in_service"], true);
    ASSERT_EQ(command("return_to_service"), 200) << daemon.output();
    ASSERT_EQ(command("return_to_service", 3), 200) << daemon.output();
    EXPECT_EQ(robot_view(socket, 2)["in_service"], true);
    stop(daemon);
  }
  DaemonProcess daemon(config, dir.path());
  ASSERT_THAT(daemon.start_ready(10s), HasSubstr("READY=1")) << daemon.output();
  EXPECT_THAT(daemon.output(), HasSubstr("0 robots kept out of service"));
  EXPECT_EQ(robot_view(socket, 2)["in_service"], true);
  stop(daemon);
}

}  // namespace
