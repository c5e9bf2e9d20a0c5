// What the Valetudo backend needs to reach and place each robot (config [backend.valetudo]).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "agents/factory_map.hpp"
#include "base/time.hpp"
#include "neato_client/neato_config.hpp"
#include "valetudo_client/calibration.hpp"

namespace roboclean::valetudo {

struct ValetudoRobotConfig {
  std::string url;  // http://10.20.0.51 (the robot's web server; no path)
  std::string username;
  std::string password;  // secret: from a credential, never logged
  std::vector<CalibrationPoint> calibration;
  // The robot's map (metaData.vendorMapId) when it was calibrated; "" = the first one seen.
  // Zone cleans are refused while the robot reports another map: its frame has moved.
  std::string map_id;
};

// Valetudo advises reading the attributes every 5-10 s (its status goes stale without a poller).
inline constexpr Duration kDefaultPollInterval{5'000};

struct ValetudoBackendConfig {
  // Robot i (1-based) is the i-th base on the factory map.
  std::vector<ValetudoRobotConfig> robots;
  std::shared_ptr<const FactoryMap> factory_map;
  // Miio robots retry a lost request for up to a minute: a robot that went offline must not
  // hold its strand that long.
  neato::Timeouts timeouts{Duration{3'000}, Duration{10'000}, 1, Duration{5'000}, Duration{3'000}};
  // The map (for the position) is a large reply: read it no more often than this per robot.
  Duration map_period{5'000};
  // Follow each robot's state-attribute stream: a pushed change makes its agent poll at once.
  // One connection per robot, of the 5 that Valetudo gives each stream.
  bool follow_state = true;
  Duration stream_backoff{1'000};  // the first wait before a lost stream is opened again
  size_t worker_threads = 4;
  size_t max_body_bytes = size_t{16} << 20;  // a factory map with segments runs to a few MiB
};

}  // namespace roboclean::valetudo
