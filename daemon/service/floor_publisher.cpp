#include "daemon/service/floor_publisher.hpp"

#include "daemon/api/controller.hpp"
#include "daemon/api/safe_text.hpp"

namespace roboclean::service {

FloorPublisher::FloorPublisher(Executor& executor, FloorView& floor, api::EventHub& hub,
                               Duration period)
    : executor_(executor), floor_(floor), hub_(hub), period_(period) {}

FloorPublisher::~FloorPublisher() {
  stop();
}

void FloorPublisher::start() {
  if (running_) return;
  running_ = true;
  timer_ = executor_.schedule_after(period_, [this] { tick(); });
}

void FloorPublisher::stop() {
  running_ = false;
  executor_.cancel(timer_);
}

void FloorPublisher::tick() {
  if (!running_) return;
  if (hub_.subscribers() > 0) {
    std::string text =
        api::safe_dump(nlohmann::json{{"robots", api::floor_robots_json(floor_.robot_spots())}});
    if (text != last_) {
      hub_.publish("floor", text);
      last_ = std::move(text);
    }
  }
  timer_ = executor_.schedule_after(period_, [this] { tick(); });
}

}  // namespace roboclean::service
