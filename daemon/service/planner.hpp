// Tasks that nobody asks for at the moment: the cleaning schedule (times of day, local time)
// and, on the simulator, the random ad hoc generator. Both submit through TaskIntake.
#pragma once

#include <spdlog/logger.h>

#include <memory>
#include <random>
#include <vector>

#include "base/executor.hpp"
#include "daemon/config/config.hpp"
#include "daemon/service/task_intake.hpp"
#include "daemon/store/store.hpp"

namespace roboclean::service {

class Planner {
 public:
  Planner(Executor& executor, FleetControl& fleet, TaskIntake& intake);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  // (Re)starts the schedule and the generator from `config`; earlier timers are dropped.
  void configure(const std::vector<config::ScheduleEntry>& schedule,
                 const config::AdhocGenerator& adhoc);
  void stop();
  // After a restart: makes each scheduled task whose time passed while robocleand was down and
  // whose deadline is still ahead, unless the store shows it was made. Returns how many.
  size_t catch_up(store::Store& store);

 private:
  void arm(size_t entry, size_t time);
  Result<TaskRecord> make(const config::ScheduleEntry& entry, TimePoint when, bool late);
  void arm_adhoc();

  Executor& executor_;
  FleetControl& fleet_;
  TaskIntake& intake_;
  std::shared_ptr<spdlog::logger> log_;
  std::vector<config::ScheduleEntry> schedule_;
  config::AdhocGenerator adhoc_;
  std::mt19937_64 rng_;
  std::vector<Executor::TimerId> timers_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace roboclean::service
