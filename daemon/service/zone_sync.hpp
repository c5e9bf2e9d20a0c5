// Zones changed at run time (the API, a reload) reach the Neato robots: when a zone's rectangle
// or name changes, each robot's boundary for it is updated (NeatoBackend::update_zone). The
// simulator needs nothing: it cleans the rectangle each task brings.
#pragma once

#include <map>
#include <memory>

#include "agents/fleet.hpp"
#include "base/logging.hpp"
#include "neato_client/neato_backend.hpp"

namespace roboclean::service {

class ZoneBoundarySync final : public FleetObserver {
 public:
  /// Call on the executor; add it to the fleet's observers afterwards.
  ZoneBoundarySync(FleetControl& fleet, neato::NeatoBackend& backend);

  void on_zones_changed() override;

 private:
  FleetControl& fleet_;
  neato::NeatoBackend& backend_;
  std::map<ZoneId, Zone> known_;
  std::shared_ptr<spdlog::logger> log_;
};

}  // namespace roboclean::service
