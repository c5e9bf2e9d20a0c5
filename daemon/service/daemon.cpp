#include "daemon/service/daemon.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <ctime>
#include <nlohmann/json.hpp>

#include "base/files.hpp"
#include "base/version.hpp"
#include "daemon/api/json.hpp"
#include "daemon/api/safe_text.hpp"
#include "daemon/api/token.hpp"
#include "daemon/config/step_period.hpp"
#include "daemon/service/metered_backend.hpp"
#include "daemon/service/reload_plan.hpp"
#include "daemon/service/robocleand.hpp"

namespace roboclean::service {
namespace {

// How often live dashboards hear where the simulated robots are.
constexpr Duration kFloorEventPeriod = std::chrono::milliseconds(500);
// How often open tasks are checked against their deadlines.
constexpr Duration kDeadlineCheckPeriod = std::chrono::seconds(5);

sigset_t handled_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  return set;
}

uint64_t monotonic_usec() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return uint64_t(ts.tv_sec) * 1'000'000 + uint64_t(ts.tv_nsec) / 1000;
}

// Zones of the config, then the changes made through the API (kept in the store).
std::vector<Zone> effective_zones(const std::vector<Zone>& configured,
                                  const store::ZoneChanges& ch) {
  std::vector<Zone> zones;
  for (const auto& z : configured) {
    if (std::find(ch.removed.begin(), ch.removed.end(), z.id) == ch.removed.end())
      zones.push_back(z);
  }
  for (const auto& z : ch.added) {
    std::erase_if(zones, [&](const Zone& o) { return o.id == z.id; });
    zones.push_back(z);
  }
  return zones;
}

}  // namespace

void Daemon::block_signals() {
  sigset_t set = handled_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

Daemon::Daemon(config::DaemonConfig config, config::LoadOptions load)
    : config_(std::move(config)), load_(std::move(load)), log_(logger("daemon")) {}

Daemon::~Daemon() {
  if (signal_thread_.joinable()) {
    uint64_t one = 1;
    (void)::write(wake_fd_, &one, sizeof one);
    signal_thread_.join();
  }
  if (signal_fd_ >= 0) ::close(signal_fd_);
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

void Daemon::notify(const std::string& message) const {
  sd_notify(0, message.c_str());
}

void Daemon::signal_loop() {
  pollfd fds[2] = {{signal_fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
  for (;;) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (fds[1].revents != 0) return;
    signalfd_siginfo info{};
    if (::read(signal_fd_, &info, sizeof info) != ssize_t(sizeof info)) continue;
    if (info.ssi_signo == SIGHUP) {
      executor_.post([this] { reload(); });
    } else {
      executor_.post([this] { shutdown(); });
    }
  }
}

int Daemon::run() {
  sigset_t set = handled_signals();
  signal_fd_ = ::signalfd(-1, &set, SFD_CLOEXEC);
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC);
  if (signal_fd_ < 0 || wake_fd_ < 0) {
    log_->critical("signalfd/eventfd: {}", std::strerror(errno));
    return kExitFailure;
  }
  signal_thread_ = std::thread([this] { signal_loop(); });
  executor_.post([this] {
    if (auto ok = start(); !ok) {
      log_->critical("{}", ok.error().message);
      notify(fmt::format("STATUS=failed to start: {}", ok.error().message));
      exit_code_ = store_corrupt_                         ? kExitDataCorrupt
                   : ok.error().code == Errc::Unsupported ? kExitConfig
                                                          : kExitFailure;
      executor_.stop();
    }
  });
  executor_.run();
  if (voice_) {  // its threads wait for the executor; it watches the fleet
    voice_->stop();
    if (fleet_.control) fleet_.control->remove_observer(voice_.get());
    voice_.reset();
  }
  sensors_.reset();  // its threads post to the executor and it watches the fleet
  if (http_) http_->stop();
  if (planner_) planner_->stop();
  if (fleet_.control && recorder_) fleet_.control->remove_observer(recorder_.get());
  if (fleet_.control && zone_sync_) fleet_.control->remove_observer(zone_sync_.get());
  log_->info("robocleand stopped");
  return exit_code_;
}

Result<void> Daemon::start() {
  apply_log_levels(config_.log.level, config_.log.components);
  info_.started = executor_.now();
  info_.version = std::string(version());
  info_.backend = config::to_string(config_.backend);
  info_.strategy = config_.strategy;
  info_.map = config_.factory_map;
  auto token = open_state();
  if (!token) return std::unexpected(token.error());
  auto figures = start_fleet();
  if (!figures) return std::unexpected(figures.error());
  if (auto ok = start_watchers(*figures); !ok) return ok;
  if (auto ok = start_api(*token); !ok) return ok;
  if (auto ok = start_voice(); !ok) return ok;
  start_mqtt();
  announce_ready(*figures);
  return {};
}

// The state and logs directories, the store and the API token (returned).
Result<std::string> Daemon::open_state() {
  if (auto ok = make_directories(config_.state_dir, 0750); !ok) return std::unexpected(ok.error());
  if (auto ok = make_directories(config_.logs_dir, 0750); !ok) return std::unexpected(ok.error());
  auto store = store::open_sqlite_store(config_.state_dir + "/roboclean.db");
  if (!store) {
    store_corrupt_ = store.error().code == Errc::Protocol;  // open_sqlite_store: corrupt file
    return std::unexpected(store.error());
  }
  store_ = std::move(*store);
  return api::ensure_api_token(config_.api.token_file);
}

// The backend, the agents, what records them, and the tasks and robots as they were.
Result<Daemon::StartFigures> Daemon::start_fleet() {
  auto backend = make_backend(executor_, config_);
  if (!backend) return std::unexpected(backend.error());
  backend_ = std::move(*backend);
  metered_ = std::make_unique<MeteredBackend>(*backend_, metrics_);
  auto changes = store_->zone_changes();
  if (!changes) return std::unexpected(changes.error());
  auto fleet = make_fleet(executor_, *metered_, config_, effective_zones(config_.zones, *changes));
  if (!fleet) return std::unexpected(fleet.error());
  fleet_ = std::move(*fleet);
  recorder_ = std::make_unique<FleetRecorder>(executor_, *store_, hub_, metrics_);
  fleet_.control->add_observer(recorder_.get());
  if (auto* neato = dynamic_cast<neato::NeatoBackend*>(backend_.get())) {
    zone_sync_ = std::make_unique<ZoneBoundarySync>(*fleet_.control, *neato);
    fleet_.control->add_observer(zone_sync_.get());
  }
  // Posted: the allocator is still telling its observers about the change.
  recorder_->on_finished_stored([this](TaskId id) {
    executor_.post([this, id] {
      if (fleet_.control) fleet_.control->forget(id);
    });
  });
  intake_ = std::make_unique<TaskIntake>(executor_, *fleet_.control, *store_, metrics_);
  if (auto ok = intake_->init(); !ok) return std::unexpected(ok.error());
  metered_->start();
  // Before the robots and the tasks come back: a robot taken out of service must not win one.
  auto kept_out = keep_robots_out_of_service();
  if (!kept_out) return std::unexpected(kept_out.error());
  fleet_.start();
  auto restored = intake_->restore();
  if (!restored) return std::unexpected(restored.error());
  prune_store();
  return StartFigures{*restored, 0, *kept_out};
}

// The planner (schedule, missed entries), the sensors, the deadline watch and the live floor.
Result<void> Daemon::start_watchers(StartFigures& figures) {
  planner_ = std::make_unique<Planner>(executor_, *fleet_.control, *intake_);
  planner_->configure(config_.schedule, config_.backend == config::BackendKind::Simulator
                                            ? config_.simulator.adhoc
                                            : config::AdhocGenerator{});
  figures.caught_up = planner_->catch_up(*store_);
  auto sensors = make_sensors(executor_, *fleet_.control, executor_, config_, *metered_,
                              [this](const TaskRequest& r) { return intake_->submit(r); });
  if (!sensors) return std::unexpected(sensors.error());
  sensors_ = std::move(*sensors);
  sensors_->on_hit_handled([this](const service::HandledHit& h) { record_alert(h); });
  sensors_->start();
  info_.sensors = [this] { return sensors_->status(); };
  info_.step = config_.backend == config::BackendKind::Simulator
                   ? config::step_period(*config_.factory_map, config_.simulator.step_period)
                   : Duration(1000);
  deadline_watch_ = std::make_unique<DeadlineWatch>(
      executor_, *fleet_.control, metrics_,
      [this](std::string_view kind, const nlohmann::json& data) { recorder_->record(kind, data); },
      info_.step, kDeadlineCheckPeriod);
  deadline_watch_->start();
  info_.floor = metered_->floor_view();
  if (info_.floor != nullptr) {
    floor_publisher_ =
        std::make_unique<FloorPublisher>(executor_, *info_.floor, hub_, kFloorEventPeriod);
    floor_publisher_->start();
  }
  return {};
}

Result<void> Daemon::start_api(const std::string& token) {
  controller_ = std::make_unique<api::Controller>(executor_, *fleet_.control, *store_, *intake_,
                                                  metrics_, info_, config_.default_deadline);
  controller_->set_event_hub(&hub_);
  http_ = std::make_unique<api::HttpApi>(executor_, *controller_, hub_, metrics_, token);
  auto endpoints = http_->start(config_.api);
  if (!endpoints) return std::unexpected(endpoints.error());
  info_.endpoints = *endpoints;
  return {};
}

Result<void> Daemon::start_voice() {
  if (!config_.speech.enabled) return {};
  auto voice = Voice::make(executor_, *fleet_.control, *controller_, config_.speech);
  if (!voice) return std::unexpected(voice.error());
  voice_ = std::move(*voice);
  voice_->start();
  info_.voice = [this] { return voice_ ? voice_->counts() : api::VoiceCounts{}; };
  return {};
}

// The broker is not needed to start: the link connects (and reconnects) on its own thread.
void Daemon::start_mqtt() {
  const config::MqttSettings& m = config_.mqtt;
  if (!m.enabled) return;
  mqtt_bridge::BridgeOptions options;
  options.topics = {m.topic_prefix + "/v1", m.discovery_prefix, mqtt_bridge::slug(m.client_id)};
  options.version = info_.version;
  for (const auto& s : config_.sensors)
    options.sensors.push_back({s.name, s.zone, s.robot});
  mqtt::LinkOptions link;
  link.broker = m.broker;
  link.client_id = m.client_id;
  link.username = m.username;
  link.password = m.password.reveal();
  link.ca_file = m.ca_file;
  link.cert_file = m.cert_file;
  link.key_file = m.key_file;
  link.keepalive = m.keepalive;
  link.availability_topic = options.topics.availability();
  mqtt_link_ = std::make_unique<mqtt::MosquittoLink>(
      std::move(link), executor_, [this] { mqtt_bridge_->on_connected(); },
      [this](mqtt::InMessage msg) { mqtt_bridge_->on_message(std::move(msg)); });
  mqtt_bridge_ = std::make_unique<mqtt_bridge::MqttBridge>(
      std::move(options), executor_, *fleet_.control, *controller_, *store_, info_, *mqtt_link_);
  fleet_.control->add_observer(mqtt_bridge_.get());
  hub_.set_listener([this](std::string_view kind, std::string_view data) {
    if (mqtt_bridge_) mqtt_bridge_->on_event(kind, data);
  });
  mqtt_bridge_->start();
  mqtt_link_->start();
  info_.mqtt = [this] {
    mqtt::LinkCounts c = mqtt_link_->counts();
    return api::MqttCounts{.connected = c.connected,
                           .connects = c.connects,
                           .connect_failures = c.connect_failures,
                           .published = c.published,
                           .refused = c.refused,
                           .received = c.received,
                           .dropped_state = c.dropped_state,
                           .dropped_events = c.dropped_events,
                           .queued = c.queued};
  };
  log_->info("MQTT: {} as {}, topics {}/v1/..., Home Assistant discovery {}", m.broker_url,
             m.client_id, m.topic_prefix,
             m.discovery_prefix.empty() ? "off" : "under " + m.discovery_prefix);
}

// The last states and events go out, then "offline", then a clean disconnect.
void Daemon::stop_mqtt() {
  if (!mqtt_link_) return;
  mqtt_bridge_->stop();
  fleet_.control->remove_observer(mqtt_bridge_.get());
  hub_.set_listener({});
  mqtt_link_->stop(Duration(2000));
}

// The watchdog's heartbeat, the log line, the event, and READY=1 for systemd.
void Daemon::announce_ready(const StartFigures& f) {
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) {
    watchdog_ = true;
    heartbeat_period_ = std::min(heartbeat_period_, Duration(int64_t(usec / 2000)));
  }
  executor_.schedule_after(heartbeat_period_, [this] { heartbeat(); });
  log_->info(
      "robocleand ready: {} backend, fleet {}, {} zones, {} unfinished tasks restored, {} missed "
      "scheduled tasks made, {} robots kept out of service; API {}; {} microphones; {} log",
      info_.backend, fleet_.kind, fleet_.control->zones().size(), f.restored, f.caught_up,
      f.kept_out, fmt::join(info_.endpoints, ", "), config_.speech.microphones.size(),
      logging_to_journal() ? "journal" : "stderr");
  recorder_->record("started", {{"restored", f.restored},
                                {"schedule_caught_up", f.caught_up},
                                {"kept_out_of_service", f.kept_out},
                                {"api", info_.endpoints}});
  notify(fmt::format("READY=1\nSTATUS={}\nX_ROBOCLEAN_API={}", status_line(),
                     fmt::join(info_.endpoints, " ")));
}

// An operator took these robots out of service (a stop for repair, a wet-clean): a restart must
// not put them back to work. Only return_to_service does. Robots are discovered after the start,
// so the fleet applies each mark as the robot's agent is made.
Result<size_t> Daemon::keep_robots_out_of_service() {
  auto marks = store_->out_of_service();
  if (!marks) return std::unexpected(marks.error());
  for (const auto& m : *marks) {
    std::string since = api::format_time(m.since);
    fleet_.control->keep_out_of_service(m.robot, fmt::format("{} (kept since {})", m.by, since));
    log_->info(
        "robot {} stays out of service, as {} set it at {}; return_to_service puts it back "
        "to work",
        m.robot, api::quote_bytes(m.by), since);
  }
  return marks->size();
}

void Daemon::prune_store() {
  auto pruned = store_->prune_finished(executor_.now() - config_.store_retention);
  if (!pruned) {
    log_->error("pruning finished tasks from the store: {}", pruned.error().message);
  } else if (*pruned > 0) {
    log_->info("{} finished tasks pruned from the store (retention {:g}d)", *pruned,
               std::chrono::duration<double, std::ratio<86'400>>(config_.store_retention).count());
  }
  executor_.schedule_after(Duration(86'400'000), [this] { prune_store(); });
}

void Daemon::record_alert(const service::HandledHit& h) {
  auto stored = intake_->record_alert(h.hit, h.decision.task, h.evidence);
  if (!stored) {
    log_->error("allergen alert from {} not stored: {}", h.hit.sensor, stored.error().message);
    return;
  }
  recorder_->record("alert", api::to_json(*stored));
}

std::string Daemon::status_line() const {
  auto robots = fleet_.control->robots();
  int online = 0;
  for (const auto& r : robots)
    online += r.online ? 1 : 0;
  int queued = 0, running = 0;
  for (const auto& t : fleet_.control->tasks()) {
    if (t.task.state == TaskState::Running) {
      ++running;
    } else if (!is_final(t.task.state)) {
      ++queued;
    }
  }
  std::string s = fmt::format("{}/{} robots online, {} tasks waiting, {} running; API {}", online,
                              robots.size(), queued, running,
                              info_.endpoints.empty() ? "-" : info_.endpoints.front());
  if (!info_.last_reload_error.empty()) s += "; last reload rejected, previous config kept";
  if (!info_.restart_needed.empty()) {
    s += fmt::format("; restart needed for: {}", fmt::join(info_.restart_needed, ", "));
  }
  return s;
}

void Daemon::heartbeat() {
  if (stopping_) return;
  // Sent from the executor: if the agents' loop stalls, systemd's watchdog notices.
  notify(fmt::format("{}STATUS={}", watchdog_ ? "WATCHDOG=1\n" : "", status_line()));
  executor_.schedule_after(heartbeat_period_, [this] { heartbeat(); });
}

void Daemon::reload() {
  if (stopping_) return;
  notify(fmt::format("RELOADING=1\nMONOTONIC_USEC={}\nSTATUS=reloading the configuration",
                     monotonic_usec()));
  log_->info("SIGHUP: reloading {}", load_.path);
  auto fresh = config::load_config(load_);
  if (!fresh) {
    metrics_.reload(false);
    info_.last_reload_error = fresh.error().message;
    log_->error("reload rejected; the running configuration stays:\n{}", fresh.error().message);
    recorder_->record("reload", {{"ok", false}, {"errors", fresh.error().message}});
    notify(fmt::format("READY=1\nSTATUS={}", status_line()));
    return;
  }
  config::DaemonConfig next = std::move(*fresh);
  ReloadPlan plan = plan_reload(config_, next);
  // What needs a restart keeps its running value, so config_ always says what is in effect.
  keep_restart_settings(next, config_);

  if (plan.needs(Apply::LogLevels)) apply_log_levels(next.log.level, next.log.components);
  // Zones of the config: new and changed ones are added; ones dropped from the config go unless
  // tasks still need them.
  if (plan.needs(Apply::Zones)) {
    for (const auto& z : next.zones) {
      auto old = std::find_if(config_.zones.begin(), config_.zones.end(),
                              [&](const Zone& o) { return o.id == z.id; });
      if (old == config_.zones.end() || *old != z) {
        if (auto ok = fleet_.control->add_zone(z); !ok) {
          log_->warn("reload: zone {}: {}", z.id, ok.error().message);
        }
      }
    }
    for (const auto& z : config_.zones) {
      bool gone = std::none_of(next.zones.begin(), next.zones.end(),
                               [&](const Zone& n) { return n.id == z.id; });
      if (gone) {
        if (auto ok = fleet_.control->remove_zone(z.id); !ok) {
          log_->warn("reload: zone {} stays: {}", z.id, ok.error().message);
        }
      }
    }
  }
  if (plan.needs(Apply::Planner)) {
    planner_->configure(next.schedule, next.backend == config::BackendKind::Simulator
                                           ? next.simulator.adhoc
                                           : config::AdhocGenerator{});
  }
  if (plan.needs(Apply::DefaultDeadline)) controller_->set_default_deadline(next.default_deadline);
  config_ = std::move(next);
  metrics_.reload(true);
  ++info_.reloads;
  info_.last_reload_error.clear();
  info_.restart_needed = plan.restart_needed;
  if (!plan.restart_needed.empty()) {
    log_->warn("restart needed for: {}", fmt::join(plan.restart_needed, ", "));
  }
  log_->info("configuration reloaded ({} zones, {} schedule entries); applied: {}",
             config_.zones.size(), config_.schedule.size(),
             plan.applied.empty() ? "none" : fmt::format("{}", fmt::join(plan.applied, ", ")));
  recorder_->record(
      "reload", {{"ok", true}, {"applied", plan.applied}, {"restart_needed", plan.restart_needed}});
  notify(fmt::format("READY=1\nSTATUS={}", status_line()));
}

void Daemon::shutdown() {
  if (stopping_) return;
  stopping_ = true;
  notify("STOPPING=1\nSTATUS=stopping");
  log_->info("stopping");
  http_->begin_shutdown();
  planner_->stop();
  if (floor_publisher_) floor_publisher_->stop();
  if (deadline_watch_) deadline_watch_->stop();
  recorder_->record("stopping", {{"send_robots_home", config_.send_robots_home_on_stop}});
  uint64_t commands_before = metered_->completed_commands();
  fleet_.shutdown(config_.send_robots_home_on_stop);
  // The backend answers the go-home commands (boundedly) before it goes away.
  metered_->stop(Duration(5000), [this, commands_before] {
    if (config_.send_robots_home_on_stop) {
      log_->info("{} robots answered the go-home command",
                 metered_->completed_commands() - commands_before);
    }
    stop_mqtt();
    executor_.stop();
  });
}

}  // namespace roboclean::service
