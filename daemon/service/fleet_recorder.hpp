// Watches the fleet: persists every task change, writes the event log, feeds the live event
// stream and the metrics. Runs on the agents' executor, like every FleetObserver.
#pragma once

#include <spdlog/logger.h>

#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "agents/fleet.hpp"
#include "base/executor.hpp"
#include "daemon/api/event_hub.hpp"
#include "daemon/api/metrics.hpp"
#include "daemon/store/store.hpp"

namespace roboclean::service {

class FleetRecorder final : public FleetObserver {
 public:
  FleetRecorder(Clock& clock, store::Store& store, api::EventHub& hub, api::Metrics& metrics);

  void on_task_changed(const TaskRecord& task) override;
  void on_auction_closed(const AuctionRecord& auction) override;
  void on_robot_changed(const RobotView& robot) override;
  void on_zones_changed() override;
  // Events the daemon itself raises (reload, alert, stop).
  void record(std::string_view kind, const nlohmann::json& data);
  // Called (on the executor) with each finished task once it is stored: it may leave memory.
  void on_finished_stored(std::function<void(TaskId)> done) { finished_stored_ = std::move(done); }

 private:
  void time_to_contain(const TaskRecord& task);

  Clock& clock_;
  store::Store& store_;
  api::EventHub& hub_;
  api::Metrics& metrics_;
  std::shared_ptr<spdlog::logger> log_;
  // Robot state last written to the event log: polls that change only the charge are not logged.
  std::map<RobotId, std::string> robot_state_;
  std::set<TaskId> contained_;  // open allergen tasks whose start was counted
  std::function<void(TaskId)> finished_stored_;
};

}  // namespace roboclean::service
