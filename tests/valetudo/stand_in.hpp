// What the Valetudo backend's tests share: a two-robot floor, its zones, and a backend config
// for the robots of a running `sim valetudo` stand-in, calibrated as a plant engineer would.
#pragma once

#include <memory>
#include <vector>

#include "agents/factory_map.hpp"
#include "neato_client/curl_transport.hpp"
#include "simulator_backend/valetudo_server/valetudo_server.hpp"
#include "tests/support/eventually.hpp"
#include "valetudo_client/event_stream.hpp"
#include "valetudo_client/valetudo_config.hpp"

namespace roboclean::valetudo::stand_in {

// Two robots, at (0, 0) and (9, 0).
constexpr const char* kMap =
    "10 6 2 0\n"
    "BEEEEEEEEB\n"
    "EEEEEEEEEE\n"
    "EEEEEEEEEE\n"
    "EEEEEEEEEE\n"
    "EEEEEEEEEE\n"
    "EEEEEEEEEE\n";
inline const Zone kWest{1, "West", {}, {0, 3, 3, 6}};
inline const Zone kEast{2, "East", {}, {6, 2, 10, 5}};

// kMap, parsed (it is a constant known to be well formed).
inline std::shared_ptr<const FactoryMap> two_robot_floor() {
  return std::make_shared<const FactoryMap>(parse_factory_map(kMap, "valetudo.map").value());
}

// The points a plant engineer would measure: three cells and where the robot's frame puts them.
inline std::vector<CalibrationPoint> measured(const sim::ValetudoFrame& f) {
  std::vector<CalibrationPoint> out;
  for (Cell c : {Cell{0, 0}, Cell{9, 0}, Cell{0, 5}}) {
    auto [x, y] = f.to_robot(c.x + 0.5, c.y + 0.5);
    out.push_back({c, {x, y}});
  }
  return out;
}

// Both robots of @p server, with timeouts short enough for tests (scaled under sanitizers).
inline ValetudoBackendConfig stand_in_config(const sim::ValetudoServer& server,
                                             std::shared_ptr<const FactoryMap> factory,
                                             const sim::ValetudoServerOptions& so,
                                             const std::string& password = {}) {
  using roboclean::testing::scaled;
  using namespace std::chrono_literals;
  ValetudoBackendConfig config;
  config.factory_map = std::move(factory);
  config.map_period = Duration{0};
  config.timeouts = {scaled(500ms), scaled(500ms), 1, scaled(500ms), scaled(1500ms)};
  config.stream_backoff = Duration{100};
  for (RobotId id : {1, 2}) {
    ValetudoRobotConfig r;
    r.url = server.url(id);
    r.username = so.username;
    r.password = password.empty() ? so.password : password;
    r.calibration = measured(server.frame(id));
    config.robots.push_back(r);
  }
  return config;
}

// The libcurl transport and event source a production backend owns, with @p config's timeouts
// (the stream's idle limit scaled for sanitizers too).
struct StandInCurl {
  std::unique_ptr<neato::CurlTransport> transport;
  std::unique_ptr<CurlEventSource> events;
};
inline StandInCurl stand_in_curl(const ValetudoBackendConfig& config) {
  using roboclean::testing::scaled;
  using namespace std::chrono_literals;
  neato::CurlOptions o;
  o.timeouts = config.timeouts;
  o.allow_http = true;
  return {std::make_unique<neato::CurlTransport>(o),
          std::make_unique<CurlEventSource>(
              CurlEventSourceOptions{scaled(500ms), scaled(2s), size_t{1} << 20})};
}

}  // namespace roboclean::valetudo::stand_in
