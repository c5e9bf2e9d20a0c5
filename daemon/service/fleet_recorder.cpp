#include "daemon/service/fleet_recorder.hpp"

#include <nlohmann/json.hpp>

#include "base/logging.hpp"
#include "daemon/api/json.hpp"
#include "daemon/api/safe_text.hpp"

namespace roboclean::service {

FleetRecorder::FleetRecorder(Clock& clock, store::Store& store, api::EventHub& hub,
                             api::Metrics& metrics)
    : clock_(clock), store_(store), hub_(hub), metrics_(metrics), log_(logger("store")) {}

void FleetRecorder::record(std::string_view kind, const nlohmann::json& data) {
  std::string text = api::safe_dump(data);  // robot names and errors come from outside
  if (auto ok = store_.append_event(clock_.now(), kind, text); !ok) {
    log_->error("event log: {}", ok.error().message);
  }
  hub_.publish(kind, text);
}

void FleetRecorder::on_task_changed(const TaskRecord& task) {
  auto ok = store_.save_task(task, clock_.now(), store::Sync::Normal);
  if (!ok) {
    log_->error("task {}: state {} not stored: {}", task.task.id, to_string(task.task.state),
                ok.error().message);
  }
  record("task", api::to_json(task));
  if (task.task.origin == TaskOrigin::Allergen) time_to_contain(task);
  // A finished task kept in memory would make a year of operation a year of RAM.
  if (ok && is_final(task.task.state) && finished_stored_) finished_stored_(task.task.id);
}

// Once per allergen task: its first start and its end, counted from the hit that made it.
void FleetRecorder::time_to_contain(const TaskRecord& task) {
  auto seconds = [&](TimePoint t) {
    return std::chrono::duration<double>(t - task.submitted).count();
  };
  if (task.started && contained_.insert(task.task.id).second) {
    metrics_.allergen_contained(seconds(*task.started));
  }
  if (task.task.state == TaskState::Done && task.finished) {
    metrics_.allergen_cleaned(seconds(*task.finished));
  }
  if (is_final(task.task.state)) contained_.erase(task.task.id);
}

void FleetRecorder::on_auction_closed(const AuctionRecord& auction) {
  metrics_.auction_closed(auction);
  // A re-auction that left the task where it was changes nothing: it stays in the auction log
  // (GET /api/v1/auctions) and the metrics. In the event log and the event stream, recontracting
  // would bury every change under one record per held task per round, each with every bid.
  if (auction.held_by && auction.winner == auction.held_by) return;
  record("auction", api::auction_event_json(auction));
}

void FleetRecorder::on_robot_changed(const RobotView& robot) {
  nlohmann::json j = api::to_json(robot);
  hub_.publish("robot", api::safe_dump(j));
  std::string key = j["online"].dump() + j["agent"].dump() +
                    (robot.status ? to_string(robot.status->state) : "") +
                    (robot.status ? robot.status->alert : "");
  auto& last = robot_state_[robot.id];
  if (last != key) {
    last = key;
    if (auto ok = store_.append_event(clock_.now(), "robot", api::safe_dump(j)); !ok) {
      log_->error("event log: {}", ok.error().message);
    }
  }
}

void FleetRecorder::on_zones_changed() {
  record("zones", nlohmann::json::object());
}

}  // namespace roboclean::service
