#include "daemon/service/zone_sync.hpp"

namespace roboclean::service {

ZoneBoundarySync::ZoneBoundarySync(FleetControl& fleet, neato::NeatoBackend& backend)
    : fleet_(fleet), backend_(backend), log_(logger("backend")) {
  for (const Zone& z : fleet_.zones())
    known_[z.id] = z;
}

void ZoneBoundarySync::on_zones_changed() {
  std::map<ZoneId, Zone> now;
  for (const Zone& z : fleet_.zones()) {
    now[z.id] = z;
    auto before = known_.find(z.id);
    // A new zone gets its boundary at its first clean; a removed one keeps it (harmless, and
    // the operator may have drawn it).
    if (before == known_.end() || (before->second.rect == z.rect && before->second.name == z.name))
      continue;
    log_->info("zone {} changed: updating its boundary on the robots", z.id);
    backend_.update_zone(z, [log = log_, id = z.id](RobotId robot, Result<bool> r) {
      if (!r) {
        log->warn(
            "zone {}: boundary on robot {} not updated ({}); the robot's next clean of "
            "the zone tries again first",
            id, robot, r.error().message);
      } else if (*r) {
        log->info("zone {}: boundary on robot {} updated", id, robot);
      }
    });
  }
  known_ = std::move(now);
}

}  // namespace roboclean::service
