// A RobotBackend that forwards to another and counts polls, poll errors, poll latency and
// commands for /metrics. The callbacks still arrive on the executor, as the inner backend
// delivers them.
#pragma once

#include <chrono>

#include "agents/robot_backend.hpp"
#include "daemon/api/metrics.hpp"

namespace roboclean::service {

class MeteredBackend final : public RobotBackend {
 public:
  MeteredBackend(RobotBackend& inner, api::Metrics& metrics) : inner_(inner), metrics_(metrics) {}

  void start() override { inner_.start(); }
  void stop(Duration grace, StoppedCallback stopped) override {
    inner_.stop(grace, std::move(stopped));
  }
  void on_status_changed(ChangedCallback changed) override {
    inner_.on_status_changed(std::move(changed));
  }
  void discover(DiscoverCallback done) override { inner_.discover(std::move(done)); }
  void query_status(RobotId robot, StatusCallback done) override {
    auto t0 = std::chrono::steady_clock::now();
    inner_.query_status(robot, [this, t0, done = std::move(done)](Result<RobotStatus> r) {
      metrics_.poll(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                    r.has_value());
      done(std::move(r));
    });
  }
  void clean_zone(RobotId robot, const Zone& zone, CommandCallback done) override {
    inner_.clean_zone(robot, zone, counted(std::move(done)));
  }
  void resume_zone(RobotId robot, const Zone& zone, int32_t swept, CommandCallback done) override {
    inner_.resume_zone(robot, zone, swept, counted(std::move(done)));
  }
  void stop_cleaning(RobotId robot, CommandCallback done) override {
    inner_.stop_cleaning(robot, counted(std::move(done)));
  }
  void pause(RobotId robot, CommandCallback done) override {
    inner_.pause(robot, counted(std::move(done)));
  }
  void resume(RobotId robot, CommandCallback done) override {
    inner_.resume(robot, counted(std::move(done)));
  }
  void send_to_base(RobotId robot, CommandCallback done) override {
    inner_.send_to_base(robot, counted(std::move(done)));
  }
  void find_me(RobotId robot, CommandCallback done) override {
    inner_.find_me(robot, counted(std::move(done)));
  }
  void bin_emptied(RobotId robot, CommandCallback done) override {
    inner_.bin_emptied(robot, counted(std::move(done)));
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
  FloorView* floor_view() override { return inner_.floor_view(); }
  // Commands answered so far (either way); read on the executor.
  uint64_t completed_commands() const { return completed_; }

 private:
  CommandCallback counted(CommandCallback done) {
    return [this, done = std::move(done)](Result<void> r) {
      ++completed_;
      metrics_.command(r.has_value());
      done(std::move(r));
    };
  }

  RobotBackend& inner_;
  api::Metrics& metrics_;
  uint64_t completed_ = 0;
};

}  // namespace roboclean::service
