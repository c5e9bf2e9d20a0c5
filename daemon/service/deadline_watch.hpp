// Looks at the open tasks every few seconds: a task that becomes overdue or at risk (see
// agents/deadline_risk.hpp) is announced once as a "deadline" event and kept in the event log;
// the counts go to /metrics.
#pragma once

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string_view>

#include "agents/deadline_risk.hpp"
#include "agents/fleet.hpp"
#include "base/executor.hpp"
#include "daemon/api/metrics.hpp"

namespace roboclean::service {

class DeadlineWatch {
 public:
  using Record = std::function<void(std::string_view kind, const nlohmann::json& data)>;
  DeadlineWatch(Executor& executor, FleetControl& fleet, api::Metrics& metrics, Record record,
                Duration step, Duration period);
  ~DeadlineWatch();
  DeadlineWatch(const DeadlineWatch&) = delete;
  DeadlineWatch& operator=(const DeadlineWatch&) = delete;

  void start();
  void stop();
  // One look now (tests, and the timer).
  void check();

 private:
  Executor& executor_;
  FleetControl& fleet_;
  api::Metrics& metrics_;
  Record record_;
  Duration step_;
  Duration period_;
  Executor::TimerId timer_ = 0;
  bool running_ = false;
  std::map<TaskId, DeadlineRisk> flagged_;
};

}  // namespace roboclean::service
