#include "valetudo_client/valetudo_backend.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <exception>
#include <utility>

#include "base/caught.hpp"

namespace roboclean::valetudo {

struct ValetudoBackend::Robot {
  Robot(RobotId robot, size_t base, const ValetudoRobotConfig& c, neato::HttpTransport& t,
        const ValetudoBackendConfig& bc, const neato::Environment& env)
      : id(robot),
        base_index(base),
        client(robot, c, t, bc.timeouts, env.sleep),
        calibration(Calibration::fit(c.calibration)),
        calibrated_map(c.map_id) {}

  const RobotId id;
  const size_t base_index;
  ValetudoClient client;
  const Result<Calibration> calibration;
  std::string events_error;  // the last one logged (its strand only): said once, not every poll

  // Written on the robot's strand, read on the executor (robot_spots) and the strand.
  mutable std::mutex mutex;
  std::string calibrated_map;  // "" until the first map read, when none is configured
  std::string map_now;
  std::optional<Cell> cell;
  std::string phase = "unknown";
  std::optional<ZoneId> zone;  // the zone this backend last started on the robot
  std::optional<SteadyTime> last_map_read;

  std::optional<RobotStatus> last_pushed;  // the follower's thread only
  std::unique_ptr<AttributeFollower> follower;
};

namespace {

const char* phase_of(const RobotStatus& s) {
  if (s.state == RobotState::Error) return "stopped";
  if (s.docked) return s.charging ? "recharging" : "docked";
  if (s.state == RobotState::Busy) {
    if (s.action == RobotAction::Docking || s.action == RobotAction::SuspendedCleaning)
      return "to base";
    if (is_cleaning(s)) return "cleaning";
    return "to zone";
  }
  return "stopped";
}

}  // namespace

ValetudoBackend::ValetudoBackend(Executor& executor, ValetudoBackendConfig config)
    : executor_(executor),
      config_(std::move(config)),
      env_(neato::Environment::system()),
      in_flight_(executor),
      pool_(config_.worker_threads) {
  neato::CurlOptions o;
  o.timeouts = config_.timeouts;
  o.allow_http = true;  // Valetudo serves plain HTTP only; keep the robots on their own VLAN
  o.max_body_bytes = config_.max_body_bytes;
  owned_transport_ = std::make_unique<neato::CurlTransport>(o);
  owned_events_ = std::make_unique<CurlEventSource>();
  events_ = owned_events_.get();
  make_robots(*owned_transport_);
}

ValetudoBackend::ValetudoBackend(Executor& executor, ValetudoBackendConfig config,
                                 neato::HttpTransport& transport, EventSource& events,
                                 neato::Environment env)
    : executor_(executor),
      config_(std::move(config)),
      env_(std::move(env)),
      events_(&events),
      in_flight_(executor),
      pool_(config_.worker_threads) {
  make_robots(transport);
}

void ValetudoBackend::make_robots(neato::HttpTransport& transport) {
  for (size_t i = 0; i < config_.robots.size(); ++i) {
    robots_.push_back(
        std::make_unique<Robot>(RobotId(i + 1), i, config_.robots[i], transport, config_, env_));
    const Robot& r = *robots_.back();
    if (!r.calibration)
      spdlog::error("valetudo: {}: not calibrated, zone cleans are refused: {}", r.client.name(),
                    r.calibration.error().message);
  }
  if (config_.factory_map) estimator_ = std::make_unique<Estimator>(config_.factory_map->grid);
}

ValetudoBackend::~ValetudoBackend() {
  alive_->store(false);
  stop_following();
  pool_.stop();
}

void ValetudoBackend::start() {
  if (!config_.follow_state) return;
  for (auto& r : robots_) {
    if (r->follower) continue;
    Robot* robot = r.get();
    r->follower = std::make_unique<AttributeFollower>(
        r->client.name(), *events_, r->client.stream_request("/api/v2/robot/state/attributes/sse"),
        [this, robot](const Attributes& a) { pushed(*robot, a); }, config_.stream_backoff);
  }
}

void ValetudoBackend::stop_following() {
  for (auto& r : robots_)
    if (r->follower) r->follower->stop();
}

// Only a change of what the agents act on wakes them: real robots push after every status
// read, mostly the same attributes (and the battery's percent, which the next poll brings).
void ValetudoBackend::pushed(Robot& r, const Attributes& a) {
  const RobotStatus s = to_status(a);
  const bool same = r.last_pushed && r.last_pushed->state == s.state &&
                    r.last_pushed->action == s.action && r.last_pushed->docked == s.docked &&
                    r.last_pushed->charging == s.charging && r.last_pushed->error == s.error;
  r.last_pushed = s;
  if (same || !alive_->load()) return;
  executor_.post([this, alive = alive_, id = r.id] {
    if (alive->load() && changed_) changed_(id);
  });
}

FollowerCounts ValetudoBackend::stream_counts(RobotId robot) {
  Robot* r = find(robot);
  return r != nullptr && r->follower ? r->follower->counts() : FollowerCounts{};
}

ValetudoBackend::Robot* ValetudoBackend::find(RobotId id) {
  if (id < 1 || size_t(id) > robots_.size()) return nullptr;
  return robots_[size_t(id - 1)].get();
}

void ValetudoBackend::stop(Duration grace, StoppedCallback stopped) {
  stopped_ = true;
  stop_following();
  in_flight_.drain(grace, std::move(stopped));
}

template <class T>
void ValetudoBackend::run(RobotId robot, std::function<void(T)> done,
                          std::function<T(Robot&)> work) {
  done = in_flight_.track(std::move(done));
  Robot* r = find(robot);
  if (stopped_ || r == nullptr) {
    Error why = stopped_ ? Error{Errc::Offline, "the Valetudo backend is stopping"}
                         : Error{Errc::NotFound, fmt::format("no Valetudo robot {}", robot)};
    executor_.post([done = std::move(done), why]() mutable { done(T(std::unexpected(why))); });
    return;
  }
  pool_.call<T>(
      fmt::format("robot:{}", robot), executor_, alive_, "valetudo", r->client.name(),
      [r, work = std::move(work)] { return work(*r); }, std::move(done));
}

void ValetudoBackend::discover(DiscoverCallback done) {
  // The configured robots are the fleet: each answers (or not) on its own strand later.
  std::vector<RobotInfo> list;
  for (size_t i = 0; i < robots_.size(); ++i) {
    // Named by its address, as the plant's network knows it.
    std::string name = config_.robots[i].url;
    if (auto at = name.find("://"); at != std::string::npos) name.erase(0, at + 3);
    while (!name.empty() && name.back() == '/')
      name.pop_back();
    list.push_back({robots_[i]->id, name, "Valetudo"});
  }
  done = in_flight_.track(std::move(done));
  executor_.post([done = std::move(done), list = std::move(list)]() mutable { done(list); });
}

Result<RobotStatus> ValetudoBackend::read_status(Robot& r) {
  auto a = r.client.attributes();
  if (!a) {
    // An unreachable robot is offline to the agents (they hand its work back after a while).
    if (a.error().code == Errc::Transport || a.error().code == Errc::Timeout)
      return fail(Errc::Offline, a.error().message);
    return std::unexpected(a.error());
  }
  RobotStatus s = to_status(*a);
  read_pose(r, s);
  // A full bin is an event, not a state: the robot stays out of service until it is dismissed.
  if (auto ev = r.client.events(); !ev) {
    if (std::exchange(r.events_error, ev.error().message) != ev.error().message)
      spdlog::warn("valetudo: {}: events not read: {}", r.client.name(), ev.error().message);
  } else if (!ev->bin_full.empty() && s.state != RobotState::Busy && s.error.empty()) {
    s.state = RobotState::Error;
    s.error = kErrorBinFull;
    s.alert = kAlertBinFull;
  }
  // Probed once while the robot answers, so that a zone clean later needs one request only.
  if (auto n = r.client.zone_count(); !n)
    spdlog::warn("valetudo: {}: zone limits not read: {}", r.client.name(), n.error().message);
  std::lock_guard g(r.mutex);
  if (!r.calibrated_map.empty() && !r.map_now.empty() && r.map_now != r.calibrated_map &&
      s.state != RobotState::Busy) {
    // Out of service, where the dashboard and the agents see it, until calibrated again.
    s.state = RobotState::Error;
    s.error = fmt::format("map changed (map id {}, calibrated on {}): calibrate again", r.map_now,
                          r.calibrated_map);
  }
  r.phase = phase_of(s);
  if (is_in_a_run(s) || (s.state == RobotState::Busy && s.action == RobotAction::SuspendedCleaning))
    s.zone = r.zone;
  return s;
}

// The map is large: read at most every map_period, and when the robot is on the move.
void ValetudoBackend::read_pose(Robot& r, const RobotStatus& status) {
  const SteadyTime now = env_.steady_now();
  {
    std::lock_guard g(r.mutex);
    const bool moving = status.state == RobotState::Busy;
    if (r.last_map_read && (now - *r.last_map_read < config_.map_period ||
                            (!moving && now - *r.last_map_read < 12 * config_.map_period)))
      return;
    r.last_map_read = now;
  }
  auto pose = r.client.map_pose();
  if (!pose) {
    spdlog::warn("valetudo: {}: map not read: {}", r.client.name(), pose.error().message);
    return;
  }
  std::lock_guard g(r.mutex);
  r.map_now = pose->map_id;
  if (r.calibrated_map.empty()) r.calibrated_map = pose->map_id;
  if (pose->robot && r.calibration) r.cell = r.calibration->to_cell(*pose->robot);
}

Result<void> ValetudoBackend::start_zone(Robot& r, const Zone& zone) {
  if (!r.calibration)
    return fail(Errc::Unsupported,
                fmt::format("{} is not calibrated ({}): run roboclean "
                            "valetudo calibrate {}",
                            r.client.name(), r.calibration.error().message, r.id));
  {
    std::lock_guard g(r.mutex);
    if (!r.calibrated_map.empty() && !r.map_now.empty() && r.map_now != r.calibrated_map)
      return fail(Errc::Rejected,
                  fmt::format("{}: its map changed (map id {}, calibrated on {}): its frame has "
                              "moved, so zone cleans wait until it is calibrated again",
                              r.client.name(), r.map_now, r.calibrated_map));
  }
  auto count = r.client.zone_count();
  if (!count) return std::unexpected(count.error());
  auto boxes = r.calibration->boxes_for(zone.rect, *count);
  if (boxes.empty()) return fail(Errc::Invalid, fmt::format("zone {} is empty", zone.id));
  auto done = r.client.command(Command::Zone, boxes);
  if (!done) return done;
  std::lock_guard g(r.mutex);
  r.zone = zone.id;
  return {};
}

void ValetudoBackend::query_status(RobotId robot, StatusCallback done) {
  run<Result<RobotStatus>>(robot, std::move(done), [this](Robot& r) { return read_status(r); });
}

void ValetudoBackend::clean_zone(RobotId robot, const Zone& zone, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [this, zone](Robot& r) { return start_zone(r, zone); });
}

void ValetudoBackend::command(RobotId robot, Command c, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [c](Robot& r) { return r.client.command(c); });
}

void ValetudoBackend::stop_cleaning(RobotId robot, CommandCallback done) {
  command(robot, Command::Stop, std::move(done));
}
void ValetudoBackend::pause(RobotId robot, CommandCallback done) {
  command(robot, Command::Pause, std::move(done));
}
void ValetudoBackend::resume(RobotId robot, CommandCallback done) {
  command(robot, Command::Start, std::move(done));
}
void ValetudoBackend::send_to_base(RobotId robot, CommandCallback done) {
  command(robot, Command::Home, std::move(done));
}
void ValetudoBackend::find_me(RobotId robot, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [](Robot& r) { return r.client.locate(); });
}
void ValetudoBackend::bin_emptied(RobotId robot, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [](Robot& r) -> Result<void> {
    auto ev = r.client.events();
    if (!ev) return std::unexpected(ev.error());
    for (const std::string& id : ev->bin_full) {
      if (auto ok = r.client.dismiss(id); !ok) return ok;
    }
    return {};
  });
}

Result<Estimate> ValetudoBackend::estimate(RobotId robot, const Zone& zone) {
  if (!estimator_) return fail(Errc::Unsupported, "estimates need factory.map in the config");
  Robot* r = find(robot);
  if (r == nullptr) return fail(Errc::NotFound, fmt::format("no Valetudo robot {}", robot));
  auto move = estimator_->base_to_zone(r->base_index, zone.rect);
  if (!move) return std::unexpected(move.error());
  return Estimate{*move, Estimator::clean_time(zone.rect)};
}

std::vector<FloorView::RobotSpot> ValetudoBackend::robot_spots() const {
  std::vector<RobotSpot> out;
  for (const auto& r : robots_) {
    std::lock_guard g(r->mutex);
    if (!r->cell) continue;
    RobotSpot s;
    s.robot = r->id;
    s.cell = *r->cell;
    s.phase = r->phase;
    s.zone = r->phase == "cleaning" ? r->zone : std::nullopt;
    out.push_back(s);
  }
  return out;
}

FloorView::Layers ValetudoBackend::layers(Duration) const {
  Layers l;
  if (config_.factory_map) {
    l.width = config_.factory_map->grid.width();
    l.height = config_.factory_map->grid.height();
    l.cleaned.assign(size_t(l.width) * size_t(l.height), 0);
  }
  return l;
}

}  // namespace roboclean::valetudo
