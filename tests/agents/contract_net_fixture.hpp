// The contract net test fixture: the allocator and its robot agents on the simulator, in
// virtual time, on a 12x6 floor with three bases and four zones. A Ledger records every task
// change and auction; `FaultyBackend` sits between the agents and the simulator to hold polls
// or make a command's reply go missing after the robot carried it out.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <map>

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
  std::vector<AuctionRecord> auctions;
  void on_task_changed(const TaskRecord& r) override {
    history[r.task.id].push_back(r.task.state);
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
  int status_queries = 0;
  int clean_commands = 0;
  std::deque<StatusCallback> held;

  void start() override { inner_.start(); }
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
    ++clean_commands;
    if (lose_next_clean_reply) {
      lose_next_clean_reply = false;
      inner_.clean_zone(robot, zone, [done = std::move(done)](Result<void>) {
        done(fail(Errc::Timeout, "no reply within 10 s"));
      });
      return;
    }
    inner_.clean_zone(robot, zone, std::move(done));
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
  Result<Estimate> estimate(RobotId robot, const Zone& zone) override {
    return inner_.estimate(robot, zone);
  }

 private:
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
  // and, after `down` seconds, starts.
  void crash_and_restart(int down = 0) {
    std::vector<TaskRecord> saved;
    for (const TaskRecord& r : allocator_->tasks()) {
      if (!is_final(r.task.state)) saved.push_back(r);
    }
    allocator_.reset();
    run(down);
    make_allocator();
    for (const TaskRecord& r : saved)
      ASSERT_TRUE(allocator_->restore(r));
    allocator_->start();
    ex_.run_for(seconds(0));
  }

  // Runs second by second, counting each second in which a robot works on a zone (travelling
  // there or cleaning it) for which it holds no open task: a run nobody accounts for, so the
  // zone's task may be given to a second robot.
  void run_checked(int seconds_to_run) {
    for (int i = 0; i < seconds_to_run; ++i) {
      run(1);
      auto tasks = allocator_->tasks();
      for (RobotId r = 1; r <= RobotId(world().robot_count()); ++r) {
        auto phase = world().phase(r);
        if (phase != sim::SimWorld::Phase::ToZone && phase != sim::SimWorld::Phase::Cleaning)
          continue;
        auto zone = world().zone(r);
        bool held = std::any_of(tasks.begin(), tasks.end(), [&](const TaskRecord& t) {
          return !is_final(t.task.state) && t.robot == r && zone && t.task.zone == *zone;
        });
        if (!held) ++unaccounted_runs_;
      }
    }
  }

  TaskId submit(ZoneId zone, int priority = 1, int deadline_s = 3600) {
    TaskRequest r;
    r.zone = zone;
    r.priority = priority;
    r.deadline = ex_.now() + seconds(deadline_s);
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
  int unaccounted_runs_ = 0;
};

}  // namespace roboclean::testing
