// Sends the robots' cells on the simulated floor to live dashboards (the "floor" event), a few
// times a second while anyone listens and something moved.
#pragma once

#include <memory>
#include <string>

#include "agents/floor_view.hpp"
#include "base/executor.hpp"
#include "daemon/api/event_hub.hpp"

namespace roboclean::service {

class FloorPublisher {
 public:
  FloorPublisher(Executor& executor, FloorView& floor, api::EventHub& hub, Duration period);
  ~FloorPublisher();
  FloorPublisher(const FloorPublisher&) = delete;
  FloorPublisher& operator=(const FloorPublisher&) = delete;

  void start();
  void stop();

 private:
  void tick();

  Executor& executor_;
  FloorView& floor_;
  api::EventHub& hub_;
  Duration period_;
  Executor::TimerId timer_ = 0;
  bool running_ = false;
  std::string last_;  // the last event sent: the same again is not sent
};

}  // namespace roboclean::service
