// The contract net test fixture: the allocator and its robot agents on the simulator, in
// virtual time, on a 12x6 floor with three bases and four zones. A Ledger records every task
// change and auction; `FaultyBackend` sits between the agents and the simulator to hold polls
// or make a command's reply go missing after the robot carried it out.
#pragma once

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <set>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/virtual_executor.hpp"
#include "simulator_backend/simulator_backend.hpp"

namespace roboclean::testing {

using std::chrono::seconds;

using std::chrono::seconds;

// 12x6 floor with three bases along the top edge.
constexpr const char* kMap =
    "12 6 3 0\n"
    "BEEEEBEEEEEB\n"
    "EEEEEEEEEEEE\n"
    "EEEEEEEEEEEE\n"
    "EEEEEEEEEEEE\n"
    "EEEEEEEEEEEE\n"
    "EEEEEEEEEEEE\n";

struct Ledger final : FleetObserver {
  std::map<TaskId, int> done;
  std::map<TaskId, std::vector<TaskState>> history;
  std::map<TaskId, std::set<RobotId>> holders;  // every robot that was ever given the task
  std::vector<AuctionRecord> auctions;
  void on_task_changed(const TaskRecord& r) override {
    if (std::getenv("ROBOCLEAN_SOAK_TRACE") != nullptr) {
      std::fprintf(stderr, "  task %d %s robot %d %s\n", int(r.task.id), to_string(r.task.state),
                   int(r.robot.value_or(0)), r.note.c_str());
    }
    history[r.task.id].push_back(r.task.state);
    if (r.robot) holders[r.task.id].insert(*r.robot);
    if (r.task.state == TaskState::Done) ++done[r.task.id];
  }
  void on_auction_closed(const AuctionRecord& a) override { auctions.push_back(a); }
};

// Forwards to the simulator; a test can hold status replies (a slow cloud) or have a clean
// command carried out while its reply is lost (Errc::Timeout).
class FaultyBackend final : public RobotBackend {
 public:
  explicit FaultyBackend(RobotBackend& inner) : inner_(inner) {}
  bool hold_status = false;
  bool lose_next_clean_reply = false;
  bool refuse_cleans = false;  // every robot refuses every start, as for a zone it cannot map
  int status_queries = 0;
  int clean_commands = 0;
  std::deque<StatusCallback> held;

  void start() override { inner_.start(); }
  // A test pushes "robot N's state changed" through this, as a Valetudo robot's stream does.
  ChangedCallback changed;
  void on_status_changed(ChangedCallback c) override { changed = std::move(c); }
  void stop(Duration grace, StoppedCallback stopped) override {
    inner_.stop(grace, std::move(stopped));
  }
  void discover(DiscoverCallback done) override { inner_.discover(std::move(done)); }
  void query_status(RobotId robot, StatusCallback done) override {
    ++status_queries;
    if (hold_status) {
      held.push_back(std::move(done));
      return;
    }
    inner_.query_status(robot, std::move(done));
  }
  void clean_zone(RobotId robot, const Zone& zone, CommandCallback done) override {
    start_run(robot, zone, 0, std::move(done));
  }
  void resume_zone(RobotId robot, const Zone& zone, int32_t swept, CommandCallback done) override {
    start_run(robot, zone, swept, std::move(done));
  }
  void stop_cleaning(RobotId robot, CommandCallback done) override {
    inner_.stop_cleaning(robot, std::move(done));
  }
  void pause(RobotId robot, CommandCallback done) override { inner_.pause(robot, std::move(done)); }
  void resume(RobotId robot, CommandCallback done) override {
    inner_.resume(robot, std::move(done));
  }
  void send_to_base(RobotId robot, CommandCallback done) override {
    inner_.send_to_base(robot, std::move(done));
  }
  void find_me(RobotId robot, CommandCallback done) override {
    inner_.find_me(robot, std::move(done));
  }
  void bin_emptied(RobotId robot, CommandCallback done) override {
    inner_.bin_emptied(robot, std::move(done));
  }
  Result<Estimate> estimate(RobotId robot, const Zone& zone) override {
    return inner_.estimate(robot, zone);
  }
  std::optional<int64_t> travel_from_here(RobotId robot, const Zone& zone) override {
    return inner_.travel_from_here(robot, zone);
  }
  void quarantine(TaskId key, const std::vector<Cell>& cells) override {
    inner_.quarantine(key, cells);
  }
  void lift_quarantine(TaskId key) override { inner_.lift_quarantine(key); }

 private:
  void start_run(RobotId robot, const Zone& zone, int32_t swept, CommandCallback done) {
    ++clean_commands;
    if (refuse_cleans) {
      inner_.query_status(robot, [done = std::move(done), zone](Result<RobotStatus>) {
        done(fail(Errc::Invalid, "no boundary for zone " + std::to_string(zone.id)));
      });
      return;
    }
    if (lose_next_clean_reply) {
      lose_next_clean_reply = false;
      done = [done = std::move(done)](Result<void>) {
        done(fail(Errc::Timeout, "no reply within 10 s"));
      };
    }
    if (swept > 0) return inner_.resume_zone(robot, zone, swept, std::move(done));
    inner_.clean_zone(robot, zone, std::move(done));
  }

  RobotBackend& inner_;
};

class ContractNet : public ::testing::Test {
 protected:
  void build(const std::string& strategy = "paper") {
    auto map = parse_factory_map(kMap, "t");
    ASSERT_TRUE(map);
    sim::SimulatorConfig sc;
    sc.dirt_per_hour_per_1000_cells = 0;
    backend_ = std::make_unique<sim::SimulatorBackend>(
        ex_, std::make_unique<sim::SimWorld>(std::move(*map), sc), seconds(1));
    faulty_ = std::make_unique<FaultyBackend>(*backend_);
    config_.agent.poll_interval = seconds(1);
    config_.agent.bid_timeout = seconds(2);
    config_.grid = &backend_->world().grid();
    strategy_ = strategy;
    make_allocator();
    backend_->start();
    allocator_->start();
    ex_.run_for(seconds(0));
  }

  void make_allocator() {
    std::vector<Zone> zones = {{1, "left", {}, Rect{0, 2, 4, 5}},
                               {2, "middle", {}, Rect{4, 2, 8, 5}},
                               {3, "right", {}, Rect{8, 2, 12, 5}},
                               {4, "bottom", {}, Rect{0, 5, 12, 6}}};
    allocator_ = std::make_unique<AllocatorAgent>(ex_, *faulty_, bus_, *make_strategy(strategy_),
                                                  config_, zones);
    allocator_->add_observer(&ledger_);
  }

  // robocleand killed and started again: the agents vanish without a word to the robots (which
  // go on with what they do); the new allocator gets the unfinished tasks as the store kept them
  // and, after `down` seconds and `before_start`, starts.
  void crash_and_restart(int down = 0, const std::function<void()>& before_start = {}) {
    std::vector<TaskRecord> saved;
    for (const TaskRecord& r : allocator_->tasks()) {
      if (!is_final(r.task.state)) saved.push_back(r);
    }
    allocator_.reset();
    run(down);
    make_allocator();
    for (const TaskRecord& r : saved)
      ASSERT_TRUE(allocator_->restore(r));
    if (before_start) before_start();
    allocator_->start();
    ex_.run_for(seconds(0));
  }

  // Runs second by second, checking the one-robot-per-task invariant. A robot that works on a
  // zone (travelling there or cleaning it) for which it holds no open task is an orphan run (a
  // cancel that could not reach it, say). An orphan run of a zone whose task was once this
  // robot's and is now held by another robot that works the zone too is the invariant broken:
  // the task was given to a second robot while the first went on with it.
  void run_checked(int seconds_to_run) {
    for (int i = 0; i < seconds_to_run; ++i) {
      run(1);
      auto tasks = allocator_->tasks();
      std::map<RobotId, ZoneId> working;
      for (RobotId r = 1; r <= RobotId(world().robot_count()); ++r) {
        auto phase = world().phase(r);
        auto zone = world().zone(r);
        if (zone &&
            (phase == sim::SimWorld::Phase::ToZone || phase == sim::SimWorld::Phase::Cleaning)) {
          working[r] = *zone;
        }
      }
      auto holds = [&](RobotId r, ZoneId zone) {
        return std::any_of(tasks.begin(), tasks.end(), [&](const TaskRecord& t) {
          return !is_final(t.task.state) && t.robot == r && t.task.zone == zone;
        });
      };
      for (auto [r, zone] : working) {
        if (holds(r, zone)) continue;
        ++orphan_seconds_;
        for (const TaskRecord& t : tasks) {
          bool taken_over = !is_final(t.task.state) && t.task.zone == zone && t.robot &&
                            *t.robot != r && working.count(*t.robot) != 0 &&
                            working[*t.robot] == zone && ledger_.holders[t.task.id].count(r) != 0;
          if (taken_over && double_cleans_++ == 0) {
            first_double_clean_ = fmt::format(
                "robot {} cleans zone {} at {} for task {}, which robot {} now holds and cleans", r,
                zone, format_duration(ex_.steady_now().time_since_epoch()), t.task.id, *t.robot);
          }
        }
      }
    }
  }

  TaskId submit(ZoneId zone, int priority = 1, int deadline_s = 3600) {
    TaskRequest r;
    r.zone = zone;
    r.priority = priority;
    r.deadline = ex_.now() + seconds(deadline_s);
    r.id = ++last_id_;  // as robocleand's intake does, so that ids survive restarts
    auto t = allocator_->submit(r);
    EXPECT_TRUE(t) << t.error().message;
    return t->task.id;
  }

  void run(int seconds_to_run) { ex_.run_for(seconds(seconds_to_run)); }
  sim::SimWorld& world() { return backend_->world(); }
  TaskRecord record(TaskId id) { return *allocator_->task(id); }

  // 30 tasks, then 40 rounds of a random robot dropping out for a while and coming back
  // (seeded), each pause `min_pause` + up to `pause_span` steps; optionally a new task in some
  // rounds; then time to finish everything.
  void run_with_random_drop_outs(uint64_t seed, int min_pause, int pause_span, bool more_tasks) {
    uint64_t x = seed;
    auto next = [&] { return (x = x * 6364136223846793005ULL + 1442695040888963407ULL) >> 33; };
    for (int i = 0; i < 30; ++i)
      submit(ZoneId(1 + next() % 4), int(1 + next() % 3));
    for (int round = 0; round < 40; ++round) {
      RobotId r = RobotId(1 + next() % 3);
      (void)world().set_online(r, false);
      run(min_pause + int(next() % uint64_t(pause_span)));
      if (more_tasks && next() % 3 == 0) submit(ZoneId(1 + next() % 4), int(1 + next() % 3));
      (void)world().set_online(r, true);
      run(min_pause + int(next() % uint64_t(pause_span)));
    }
    run(20000);
  }

  void expect_all_done_once() {
    for (const auto& r : allocator_->tasks()) {
      EXPECT_EQ(r.task.state, TaskState::Done) << "task " << r.task.id;
      EXPECT_EQ(ledger_.done[r.task.id], 1) << "task " << r.task.id;
    }
  }

  VirtualExecutor ex_;
  InProcessBus bus_{ex_};
  std::unique_ptr<sim::SimulatorBackend> backend_;
  std::unique_ptr<FaultyBackend> faulty_;
  AllocatorConfig config_;
  std::string strategy_;
  std::unique_ptr<AllocatorAgent> allocator_;
  Ledger ledger_;
  int double_cleans_ = 0;           // robot-seconds of a run done twice at once: must stay 0
  int orphan_seconds_ = 0;          // robot-seconds of runs nobody holds a task for
  std::string first_double_clean_;  // what the first such second looked like
  TaskId last_id_ = 0;
};

}  // namespace roboclean::testing
