// One Valetudo robot over its REST API v2 (plain HTTP on the plant LAN, optional basic auth).
// Blocking and thread-safe per robot; ValetudoBackend runs it on that robot's strand.
#pragma once

#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "neato_client/http_transport.hpp"
#include "valetudo_client/event_stream.hpp"
#include "valetudo_client/valetudo_config.hpp"
#include "valetudo_client/valetudo_state.hpp"

namespace roboclean::valetudo {

// BasicControlCapability actions, and the zone clean.
enum class Command : uint8_t { Start, Stop, Pause, Home, Zone };
const char* to_string(Command c);

// What the attributes say about a command whose answer was lost.
enum class Verdict : uint8_t { Applied, NotApplied, Unknown };
Verdict command_verdict(Command c, const Attributes& now);

struct RobotIdentity {
  std::string manufacturer;
  std::string model;
};

class ValetudoClient {
 public:
  /// @p sleep blocks the calling worker (injected, so that tests do not wait).
  ValetudoClient(RobotId id, ValetudoRobotConfig config, neato::HttpTransport& transport,
                 neato::Timeouts timeouts, std::function<void(Duration)> sleep);

  Result<RobotIdentity> identity();
  Result<Attributes> attributes();
  Result<MapPose> map_pose();
  /// How many boxes one zone request may carry (ZoneCleaningCapability/properties), cached.
  Result<int32_t> zone_count();
  /// A command; when its answer is lost, the robot's state decides whether it ran, and it is
  /// never sent again blindly.
  Result<void> command(Command c, const std::vector<RobotBox>& boxes = {});
  Result<void> locate();
  Result<Events> events();
  /// Dismisses an event ("ok"), as the robot's own UI does once the bin is emptied.
  Result<void> dismiss(const std::string& event_id);

  /// The GET of one of the robot's event streams (@p path: "/api/v2/robot/state/attributes/sse"),
  /// with its credentials.
  EventSource::Request stream_request(std::string_view path) const;

  // "robot 2 (http://10.20.0.51)": how errors and logs name it (never with credentials).
  const std::string& name() const { return name_; }

 private:
  neato::Exchange send(std::string_view method, std::string_view path, std::string body = {});
  Result<nlohmann::json> get_json(std::string_view path);
  // The typed error for a reply that is not 200 (@p what: "zone clean", ...).
  Error reply_error(const neato::HttpResponse& r, std::string_view what) const;
  Result<void> settle(Command c, const Error& failure, bool may_be_in_flight);

  RobotId id_;
  ValetudoRobotConfig config_;
  neato::HttpTransport& transport_;
  neato::Timeouts timeouts_;
  std::function<void(Duration)> sleep_;
  std::string name_;
  std::string base_url_;
  std::string authorization_;  // "Basic ..." or ""
  std::mutex mutex_;
  std::optional<int32_t> zone_count_;
};

// The body of a ZoneCleaningCapability PUT: all four corners as integers, y down.
nlohmann::json zone_request(const std::vector<RobotBox>& boxes);

}  // namespace roboclean::valetudo
