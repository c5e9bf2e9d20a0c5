#include "neato_client/neato_client.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

namespace roboclean::neato {

using nlohmann::json;

NeatoClient::NeatoClient(NeatoBackendConfig config, HttpTransport& transport, Environment env)
    : config_(std::move(config)),
      env_(std::move(env)),
      beehive_(config_, transport, env_),
      nucleo_(config_, transport, env_),
      bindings_(config_.zones) {
  order_ = config_.robots;
}

uint64_t NeatoClient::list_fetches() const {
  std::lock_guard g(mutex_);
  return list_fetches_;
}

std::optional<std::string> NeatoClient::serial(RobotId robot) const {
  std::lock_guard g(mutex_);
  if (robot < 1 || size_t(robot) > order_.size()) return std::nullopt;
  return order_[size_t(robot) - 1];
}

Result<std::vector<RobotInfo>> NeatoClient::refresh_locked() {
  auto list = beehive_.robots();
  std::lock_guard g(mutex_);
  ++list_fetches_;
  if (!list) return std::unexpected(list.error());
  robots_.clear();
  for (auto& r : *list) {
    // Without a configured order, robots keep the number they were first given.
    if (config_.robots.empty() && std::find(order_.begin(), order_.end(), r.serial) == order_.end())
      order_.push_back(r.serial);
    robots_[r.serial] = std::move(r);
  }
  listed_ = true;
  stale_ = false;
  not_found_.clear();
  std::vector<RobotInfo> out;
  for (size_t i = 0; i < order_.size(); ++i) {
    auto it = robots_.find(order_[i]);
    if (it == robots_.end()) {
      spdlog::warn("neato: robot {} is not in the account's robot list", order_[i]);
      continue;
    }
    out.push_back({RobotId(i + 1), it->second.name, it->second.model});
  }
  return out;
}

Result<std::vector<RobotInfo>> NeatoClient::discover() {
  std::lock_guard g(list_mutex_);
  return refresh_locked();
}

Result<NeatoRobot> NeatoClient::robot(RobotId id) {
  bool fetch;
  {
    std::lock_guard g(mutex_);
    fetch = !listed_ || stale_;
  }
  if (fetch) {
    std::lock_guard g(list_mutex_);
    bool still;
    {
      std::lock_guard g2(mutex_);
      still = !listed_ || stale_;
    }
    if (still) {
      if (auto r = refresh_locked(); !r) return std::unexpected(r.error());
    }
  }
  std::lock_guard g(mutex_);
  if (id < 1 || size_t(id) > order_.size())
    return fail(Errc::NotFound, fmt::format("no Neato robot {}", id));
  auto it = robots_.find(order_[size_t(id) - 1]);
  if (it == robots_.end())
    return fail(Errc::Offline,
                fmt::format("robot {} is not in the account's robot list", order_[size_t(id) - 1]));
  return it->second;
}

Result<json> NeatoClient::message(RobotId id, std::string_view cmd, const json& params,
                                  Idempotency idempotency, bool* ambiguous) {
  auto r = robot(id);
  if (!r) return std::unexpected(r.error());
  auto reply = nucleo_.send(*r, cmd, params, idempotency, ambiguous);
  std::lock_guard g(mutex_);
  if (!reply && reply.error().code == Errc::Offline) {
    // A changed secret key or nucleo_url also gives 404: after a few, read the list again.
    if (++not_found_[r->serial] >= config_.retry.not_found_before_refresh) {
      stale_ = true;
      not_found_[r->serial] = 0;
    }
  } else if (reply) {
    not_found_[r->serial] = 0;
  }
  return reply;
}

Result<NeatoState> NeatoClient::state_reply(RobotId id, const json& reply) {
  auto serial = this->serial(id);
  auto s = parse_state(reply, serial.value_or("?"));
  if (!s) return s;
  std::lock_guard g(mutex_);
  if (!s->services.empty()) services_[*serial] = s->services;
  if (!s->boundary_id.empty()) {
    for (const auto& b : bindings_)
      if (b.serial == *serial && b.boundary_id == s->boundary_id) s->status.zone = b.zone;
  }
  return s;
}

Result<NeatoState> NeatoClient::state(RobotId robot) {
  auto reply = message(robot, "getRobotState");
  if (!reply) return std::unexpected(reply.error());
  return state_reply(robot, *reply);
}

Verdict command_verdict(std::string_view cmd, const NeatoState& state,
                        std::string_view boundary_id) {
  const RobotStatus& s = state.status;
  const bool cleaning = s.state == RobotState::Busy && (s.action == RobotAction::HouseCleaning ||
                                                        s.action == RobotAction::MapCleaning ||
                                                        s.action == RobotAction::SpotCleaning);
  const bool idle = s.state == RobotState::Idle || s.state == RobotState::Error;
  if (cmd == "startCleaning") {
    if (cleaning) {
      // Busy on another boundary: not our run (the robot would have refused ours).
      if (!boundary_id.empty() && !state.boundary_id.empty() && state.boundary_id != boundary_id)
        return Verdict::NotApplied;
      return Verdict::Applied;
    }
    return idle || s.state == RobotState::Busy ? Verdict::NotApplied : Verdict::Unknown;
  }
  if (cmd == "stopCleaning") return idle ? Verdict::Applied : Verdict::NotApplied;
  if (cmd == "pauseCleaning")
    return s.state == RobotState::Paused ? Verdict::Applied : Verdict::NotApplied;
  if (cmd == "resumeCleaning") {
    if (cleaning) return Verdict::Applied;
    return s.state == RobotState::Paused || idle ? Verdict::NotApplied : Verdict::Unknown;
  }
  if (cmd == "sendToBase") {
    if ((s.state == RobotState::Busy && s.action == RobotAction::Docking) || (idle && s.docked))
      return Verdict::Applied;
    return Verdict::NotApplied;
  }
  return Verdict::Unknown;
}

CommandStats NeatoClient::command_stats() const {
  std::lock_guard g(mutex_);
  return stats_;
}

Result<NeatoState> NeatoClient::run_command(RobotId robot, std::string_view cmd, const json& params,
                                            std::string_view boundary_id) {
  bool ambiguous = false;
  {
    std::lock_guard g(mutex_);
    ++stats_.commands;
  }
  auto reply = message(robot, cmd, params, Idempotency::Command, &ambiguous);
  std::optional<Error> failure;
  if (reply) {
    auto s = state_reply(robot, *reply);
    if (s) return s;
    // result "ok" came, so the robot took the command; only its state is unreadable.
    failure = s.error();
  } else if (!ambiguous) {
    return std::unexpected(reply.error());
  } else {
    failure = reply.error();
  }
  // Never send the command again: the robot may have run it. Its state tells.
  {
    std::lock_guard g(mutex_);
    ++stats_.ambiguous;
  }
  auto read_verdict = [&](Result<NeatoState>& now) {
    for (int attempt = 0; attempt < 3 && !now; ++attempt)
      now = state(robot);
    return now ? command_verdict(cmd, *now, boundary_id) : Verdict::Unknown;
  };
  Result<NeatoState> now = fail(Errc::Transport, "not read");
  Verdict v = read_verdict(now);
  if (v == Verdict::NotApplied && !reply && failure->code == Errc::Timeout &&
      config_.timeouts.settle > Duration{0}) {
    // The request may still be in flight: a read that overtook it proves nothing yet.
    const std::string alert_before = now->status.alert;
    env_.sleep(config_.timeouts.settle);
    now = fail(Errc::Transport, "not read");
    v = read_verdict(now);
    // A short run may have started and ended meanwhile: its end leaves the run-completed alert.
    if (v == Verdict::NotApplied && cmd == "startCleaning" &&
        now->status.alert == kAlertRunCompleted && alert_before != kAlertRunCompleted)
      v = Verdict::Applied;
  }
  std::lock_guard g(mutex_);
  if (v == Verdict::Applied) {
    ++stats_.reconciled_applied;
    spdlog::info("neato: {}; the robot's state shows it was carried out", failure->message);
    return now;
  }
  if (reply) {
    // The robot said "ok": trust that over an unclear state.
    ++stats_.reconciled_applied;
    if (now) return now;
    return std::unexpected(*failure);
  }
  const Errc code = failure->code == Errc::Timeout ? Errc::Timeout : Errc::Transport;
  if (v == Verdict::NotApplied) {
    ++stats_.reconciled_not_applied;
    return fail(code, failure->message + "; the robot's state shows it was not carried out");
  }
  ++stats_.unresolved;
  return fail(code, failure->message + (now ? "; the robot's state does not tell whether it ran"
                                            : "; the robot's state could not be read to check: " +
                                                  now.error().message));
}

Result<NeatoState> NeatoClient::command(RobotId robot, std::string_view cmd) {
  json params = nullptr;
  if (cmd == "startCleaning") {
    auto p = house_clean_params(services(robot), config_.clean_mode, config_.navigation_mode);
    if (!p) return std::unexpected(p.error());
    params = *p;
  }
  return run_command(robot, cmd, params, {});
}

Result<void> NeatoClient::find_me(RobotId robot) {
  auto reply = message(robot, "findMe");
  if (!reply) return std::unexpected(reply.error());
  return {};
}

Result<void> NeatoClient::dismiss_current_alert(RobotId robot) {
  auto reply = message(robot, "dismissCurrentAlert");
  if (!reply) return std::unexpected(reply.error());
  return {};
}

Result<json> NeatoClient::get_map_boundaries(RobotId robot, const std::string& map_id) {
  auto reply = message(robot, "getMapBoundaries", json{{"mapId", map_id}});
  if (!reply) return std::unexpected(reply.error());
  const json* b = nullptr;
  if (auto d = reply->find("data");
      d != reply->end() && d->is_object() && d->contains("boundaries"))
    b = &(*d)["boundaries"];
  if (b == nullptr || !b->is_array())
    return fail(Errc::Protocol, "getMapBoundaries: reply has no data.boundaries array");
  return *b;
}

Result<json> NeatoClient::set_map_boundaries(RobotId robot, const std::string& map_id,
                                             const json& boundaries) {
  auto reply =
      message(robot, "setMapBoundaries", json{{"mapId", map_id}, {"boundaries", boundaries}});
  if (!reply) return std::unexpected(reply.error());
  return *reply;
}

Result<std::vector<PersistentMap>> NeatoClient::persistent_maps(RobotId id) {
  auto r = robot(id);
  if (!r) return std::unexpected(r.error());
  return beehive_.persistent_maps(r->serial);
}

Services NeatoClient::services(RobotId id) {
  auto serial = this->serial(id);
  {
    std::lock_guard g(mutex_);
    if (serial) {
      auto it = services_.find(*serial);
      if (it != services_.end()) return it->second;
    }
  }
  // Not polled yet: ask, so that the parameters match what the robot advertises.
  if (auto s = state(id)) return s->services;
  return {};
}

Result<ZoneBinding> NeatoClient::binding(RobotId id, const NeatoRobot& robot, const Zone& zone) {
  {
    std::lock_guard g(mutex_);
    for (const auto& b : bindings_)
      if (b.zone == zone.id && b.serial == robot.serial) return b;
  }
  if (!config_.create_boundaries)
    return fail(Errc::Unsupported, fmt::format("no boundary configured for zone {} on robot {}",
                                               zone.id, robot.serial));
  return create_boundary(id, robot, zone);
}

Result<ZoneBinding> NeatoClient::create_boundary(RobotId id, const NeatoRobot& robot,
                                                 const Zone& zone) {
  const Services svc = services(id);
  auto maps_version = svc.find("maps");
  if (maps_version == svc.end() || maps_version->second != "basic-2")
    return fail(
        Errc::Unsupported,
        fmt::format("robot {} cannot hold zones (maps service must be basic-2)", robot.serial));
  if (!config_.factory_map)
    return fail(Errc::Unsupported, "creating boundaries needs the factory map in the config");
  auto maps = beehive_.persistent_maps(robot.serial);
  if (!maps) return std::unexpected(maps.error());
  if (maps->empty())
    return fail(Errc::Unsupported, fmt::format("robot {} has no persistent map", robot.serial));
  const std::string map_id = maps->front().id;
  auto existing = get_map_boundaries(id, map_id);
  if (!existing) return std::unexpected(existing.error());
  const std::string name = boundary_name(zone);
  // Checked reads only: a boundary's fields may have any type.
  auto text = [](const json& o, const char* key) -> std::string_view {
    auto it = o.find(key);
    return it != o.end() && it->is_string() ? std::string_view(it->get_ref<const std::string&>())
                                            : std::string_view();
  };
  // Ours under any name of the zone: a zone renamed or resized since keeps its boundary.
  auto find_named = [&](const json& list) -> std::string {
    for (const auto& b : list)
      if (b.is_object() && is_zone_boundary_name(text(b, "name"), zone.id) &&
          text(b, "type") == "polygon" && !text(b, "id").empty())
        return std::string(text(b, "id"));
    return "";
  };
  std::string boundary_id = find_named(*existing);
  if (!boundary_id.empty()) {
    // Made in an earlier run: the zone may have changed while we were away.
    json all = *existing;
    bool changed = false;
    for (auto& b : all)
      if (b.is_object() && text(b, "id") == boundary_id)
        changed = fit_boundary(b, zone, config_.factory_map->grid, true);
    if (changed) {
      if (auto reply = set_map_boundaries(id, map_id, all); !reply)
        return std::unexpected(reply.error());
      spdlog::info("neato: updated boundary '{}' for zone {} on robot {}", name, zone.id,
                   robot.serial);
    }
  } else {
    json all = *existing;  // setMapBoundaries replaces the whole list
    all.push_back(zone_boundary(zone, config_.factory_map->grid));
    auto reply = set_map_boundaries(id, map_id, all);
    if (!reply) return std::unexpected(reply.error());
    auto after = get_map_boundaries(id, map_id);
    if (!after) return std::unexpected(after.error());
    boundary_id = find_named(*after);
    if (boundary_id.empty())
      return fail(Errc::Protocol, "setMapBoundaries: the new boundary did not appear");
    spdlog::info("neato: created boundary '{}' for zone {} on robot {}", name, zone.id,
                 robot.serial);
  }
  ZoneBinding b{zone.id, robot.serial, map_id, boundary_id};
  std::lock_guard g(mutex_);
  bindings_.push_back(b);
  return b;
}

Result<NeatoState> NeatoClient::clean_zone(RobotId id, const Zone& zone) {
  auto r = robot(id);
  if (!r) return std::unexpected(r.error());
  auto b = binding(id, *r, zone);
  if (!b) return std::unexpected(b.error());
  bool stale;
  {
    std::lock_guard g(mutex_);
    stale = stale_boundaries_.contains({r->serial, zone.id});
  }
  // A zone changed while the robot could not be told: never clean the old rectangle.
  if (stale) {
    if (auto u = update_boundary(id, *r, zone); !u)
      return fail(u.error().code, fmt::format("robot {}: the boundary of zone {} is out of date "
                                              "and could not be updated: {}",
                                              r->serial, zone.id, u.error().message));
  }
  auto params = zone_clean_params(services(id), *b, config_.clean_mode, config_.navigation_mode);
  if (!params) return std::unexpected(params.error());
  // No fallback to category 2 (as pybotvac does): that would clean the whole floor.
  auto s = run_command(id, "startCleaning", *params, b->boundary_id);
  if (s && s->status.alert.starts_with("nav_floorplan"))
    return fail(Errc::Rejected, fmt::format("robot {}: zone clean refused: {} ({})", r->serial,
                                            describe_code(s->status.alert), s->status.alert));
  if (s && !s->status.zone) s->status.zone = zone.id;
  return s;
}

std::optional<ZoneId> NeatoClient::zone_of(RobotId robot, const std::string& boundary_id) const {
  auto serial = this->serial(robot);
  std::lock_guard g(mutex_);
  for (const auto& b : bindings_)
    if (serial && b.serial == *serial && b.boundary_id == boundary_id) return b.zone;
  return std::nullopt;
}

}  // namespace roboclean::neato
