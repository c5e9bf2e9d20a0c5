#include "daemon/allergen_pipeline.hpp"

#include <fmt/format.h>

#include <cstdio>

#include "nir_sensor/link/ble_transport.hpp"
#include "nir_sensor/link/fd_transport.hpp"
#include "nir_sensor/link/rfcomm_transport.hpp"

namespace roboclean::daemon {
namespace {

constexpr std::pair<SensorTransport, const char*> kTransportNames[] = {
    {SensorTransport::Emulated, "emulated"}, {SensorTransport::Tty, "serial"},
    {SensorTransport::UnixSocket, "unix"},   {SensorTransport::Ble, "ble"},
    {SensorTransport::Rfcomm, "rfcomm"},
};

Result<std::unique_ptr<nir::Transport>> make_link(const AllergenSensorConfig& c,
                                                  const std::string& emulator_path,
                                                  const Clock& clock) {
  std::unique_ptr<nir::Transport> inner;
  switch (c.transport) {
    case SensorTransport::Emulated:
      inner = std::make_unique<nir::TtyTransport>(emulator_path, clock);
      break;
    case SensorTransport::Tty:
      inner = std::make_unique<nir::TtyTransport>(c.address, clock);
      break;
    case SensorTransport::UnixSocket:
      inner = std::make_unique<nir::UnixSocketTransport>(c.address, clock);
      break;
    case SensorTransport::Ble: {
      nir::BleConfig ble;
      ble.device_address = c.address;
      inner = std::make_unique<nir::BleUartTransport>(ble, clock);
      break;
    }
    case SensorTransport::Rfcomm: {
      auto address = nir::parse_rfcomm_address(c.address, c.rfcomm_channel);
      if (!address) return std::unexpected(address.error());
      inner = std::make_unique<nir::RfcommTransport>(*address, clock);
      break;
    }
  }
  if (c.transport != SensorTransport::Emulated && c.address.empty()) {
    return fail(Errc::Invalid, fmt::format("{} link needs an address", to_string(c.transport)));
  }
  return std::make_unique<nir::ReconnectingTransport>(std::move(inner), clock, c.backoff);
}

nir::SensorStationConfig station_config(const AllergenSensorConfig& c) {
  nir::SensorStationConfig s;
  s.name = c.name;
  s.robot = c.robot;
  s.fixed_zone = c.zone;
  s.link = c.link;
  s.references = c.references;
  s.quality = c.quality;
  s.detector.consecutive = c.consecutive;
  s.detector.allergens = c.allergens;
  s.detector.min_score = c.min_score;
  s.scan_interval = c.scan_interval;
  return s;
}

}  // namespace

Result<SensorTransport> parse_sensor_transport(const std::string& word) {
  for (auto [t, name] : kTransportNames) {
    if (word == name) return t;
  }
  return fail(Errc::Invalid,
              fmt::format("\"{}\" is not ble, rfcomm, serial, unix or emulated", word));
}

const char* to_string(SensorTransport t) {
  for (auto [tt, name] : kTransportNames) {
    if (tt == t) return name;
  }
  return "?";
}

AllergenPipeline::AllergenPipeline(Executor& executor, FleetControl& fleet,
                                   AllergenPipelineConfig config, nir::AllergenLog log,
                                   sim::SimWorld* world)
    : executor_(executor),
      fleet_(fleet),
      config_(std::move(config)),
      world_(world),
      log_(std::move(log)),
      tasks_(fleet, AllergenTaskConfig{config_.priority, config_.deadline}, config_.submit) {}

Result<std::unique_ptr<AllergenPipeline>> AllergenPipeline::create(Executor& executor,
                                                                   FleetControl& fleet,
                                                                   const Clock& clock,
                                                                   AllergenPipelineConfig config,
                                                                   sim::SimWorld* world) {
  auto log = nir::AllergenLog::open(config.log_path);
  if (!log) return std::unexpected(log.error());
  std::unique_ptr<AllergenPipeline> p(
      new AllergenPipeline(executor, fleet, std::move(config), std::move(*log), world));
  std::map<std::string, std::shared_ptr<const nir::AllergenModel>> models;  // one per file
  std::set<std::string> names;
  for (const AllergenSensorConfig& c : p->config_.sensors) {
    auto where = [&](const Error& e) {
      return Error{e.code, fmt::format("allergen sensor '{}': {}", c.name, e.message)};
    };
    if (c.name.empty() || !names.insert(c.name).second) {
      return fail(Errc::Invalid, fmt::format("allergen sensor '{}': names must be unique and "
                                             "non-empty",
                                             c.name));
    }
    if (c.robot.has_value() == c.zone.has_value()) {
      return std::unexpected(where({Errc::Invalid, "give either a robot or a fixed zone"}));
    }
    if (c.consecutive < 1) return std::unexpected(where({Errc::Invalid, "M must be >= 1"}));
    auto& model = models[c.model_path];
    if (!model) {
      auto loaded = nir::AllergenModel::load(c.model_path);
      if (!loaded) return std::unexpected(where(loaded.error()));
      model = std::make_shared<const nir::AllergenModel>(std::move(*loaded));
    }
    Sensor s;
    s.config = c;
    nir::WhiteTarget white = c.white_tile;
    if (c.transport == SensorTransport::Emulated) {
      nir::MaterialLibrary library = nir::MaterialLibrary::builtin();
      if (!c.emulator_library.empty()) {
        auto loaded = nir::MaterialLibrary::load_directory(c.emulator_library);
        if (!loaded) return std::unexpected(where(loaded.error()));
        loaded->add_missing(library);
        library = std::move(*loaded);
      }
      if (!library.contains(p->config_.floor_material)) {
        return std::unexpected(where(
            {Errc::Invalid, fmt::format("floor material '{}' is not in the emulator's library",
                                        p->config_.floor_material)}));
      }
      nir::EmulatorConfig ec;
      ec.material = p->config_.floor_material;
      ec.noise = c.emulator_noise;
      ec.seed = c.emulator_seed;
      ec.serial = "EMU-" + c.name;
      s.emulator = std::make_unique<nir::NironeEmulator>(std::move(library), ec);
      auto server = nir::EmulatorServer::open_pty(*s.emulator);
      if (!server) return std::unexpected(where(server.error()));
      s.server = std::move(*server);
      s.server->start();
      white = [emu = s.emulator.get()](bool on) -> Result<void> {
        emu->set_white_tile(on);
        return {};
      };
    } else if (!white && c.white_tile_on_base && c.robot) {
      white = [self = p.get(), robot = *c.robot](bool on) -> Result<void> {
        if (on && !self->robot_docked(robot)) {
          return fail(Errc::NotOnBase,
                      fmt::format("robot {} is not on its base, where the white tile is", robot));
        }
        return {};
      };
    }
    auto link = make_link(c, s.server ? s.server->path() : std::string(), clock);
    if (!link) return std::unexpected(where(link.error()));
    nir::ZoneSource zone;
    if (c.robot) {
      zone = [self = p.get(), robot = *c.robot] { return self->robot_zone(robot); };
    }
    s.station = std::make_unique<nir::SensorStation>(station_config(c), std::move(*link), clock,
                                                     model, std::move(white), std::move(zone));
    s.station->on_hit([self = p.get()](const nir::StationHit& h) { self->handle_hit(h); });
    s.station->on_log([self = p.get()](const std::string& line) { self->log(line); });
    p->sensors_.push_back(std::move(s));
  }
  if (world) {
    world->on_cell_cleaned(
        [self = p.get()](const sim::CleanedCell& c) { self->on_cell_cleaned(c); });
  }
  fleet.add_observer(p.get());
  return p;
}

AllergenPipeline::~AllergenPipeline() {
  stop();
  *alive_ = false;  // hits already posted to the executor find us gone
  if (world_) world_->on_cell_cleaned({});
  fleet_.remove_observer(this);
  for (Sensor& s : sensors_) {
    if (s.server) s.server->stop();
  }
}

void AllergenPipeline::start() {
  for (Sensor& s : sensors_)
    s.station->start();
}

void AllergenPipeline::stop() {
  for (Sensor& s : sensors_)
    s.station->stop();
}

void AllergenPipeline::log(const std::string& line) const {
  if (config_.log) {
    config_.log(line);
  } else {
    std::fprintf(stderr, "roboclean allergen: %s\n", line.c_str());
  }
}

std::vector<SensorStatus> AllergenPipeline::status() const {
  std::vector<SensorStatus> out;
  for (const Sensor& s : sensors_)
    out.push_back({s.config.name, s.station->describe(), s.station->counters()});
  return out;
}

nir::NironeEmulator* AllergenPipeline::emulator(const std::string& sensor) {
  for (Sensor& s : sensors_) {
    if (s.config.name == sensor) return s.emulator.get();
  }
  return nullptr;
}

const AllergenSensorConfig* AllergenPipeline::sensor_config(const std::string& sensor) const {
  for (const Sensor& s : sensors_) {
    if (s.config.name == sensor) return &s.config;
  }
  return nullptr;
}

nir::SensorStation* AllergenPipeline::station(const std::string& sensor) {
  for (Sensor& s : sensors_) {
    if (s.config.name == sensor) return s.station.get();
  }
  return nullptr;
}

std::optional<ZoneId> AllergenPipeline::robot_zone(RobotId robot) const {
  std::lock_guard lock(zones_mutex_);
  auto it = robot_zone_.find(robot);
  if (it == robot_zone_.end()) return std::nullopt;
  return it->second;
}

bool AllergenPipeline::robot_docked(RobotId robot) const {
  std::lock_guard lock(zones_mutex_);
  return docked_.contains(robot);
}

void AllergenPipeline::show_material(RobotId robot, const std::string& material) {
  for (Sensor& s : sensors_) {
    if (!s.emulator || s.config.robot != robot) continue;
    if (!s.emulator->set_material(material)) {
      // A dirt material the emulator's library lacks: the sensor sees plain floor, and says so.
      log(fmt::format("{}: material '{}' is not in the emulator's library; showing '{}'",
                      s.config.name, material, config_.floor_material));
      (void)s.emulator->set_material(config_.floor_material);
    }
  }
}

void AllergenPipeline::on_cell_cleaned(const sim::CleanedCell& cell) {
  const auto& names = world_->materials();
  bool marked = cell.material != 0 && cell.material < names.size();
  show_material(cell.robot, marked ? names[cell.material] : config_.floor_material);
  if (cell.zone) {
    std::lock_guard lock(zones_mutex_);
    robot_zone_[cell.robot] = *cell.zone;
  }
}

void AllergenPipeline::on_robot_changed(const RobotView& robot) {
  // A real robot cannot report its position: the zone of the task it runs is the best guess
  // (also while it drives there). The simulator's cleaned cells refine it.
  std::optional<ZoneId> zone;
  if (robot.running) {
    if (auto t = fleet_.task(*robot.running)) zone = t->task.zone;
  }
  {
    std::lock_guard lock(zones_mutex_);
    if (robot.status && robot.status->docked) {
      docked_.insert(robot.id);
    } else {
      docked_.erase(robot.id);
    }
    if (zone) {
      robot_zone_[robot.id] = *zone;
    } else {
      robot_zone_.erase(robot.id);
    }
  }
  if (!zone && world_) show_material(robot.id, config_.floor_material);  // off the powder
}

void AllergenPipeline::handle_hit(const nir::StationHit& h) {
  auto logged = [&] {
    std::lock_guard lock(log_mutex_);
    auto ok = log_.append(h.hit);
    if (!ok) log(fmt::format("allergen log {}: {}", log_.path(), ok.error().message));
    return std::chrono::steady_clock::now();
  }();
  log(fmt::format("{}: allergen hit: {} (score {:.2f}) in zone {}", h.hit.sensor, h.hit.material,
                  h.hit.score, h.hit.zone ? std::to_string(*h.hit.zone) : "unknown"));
  executor_.post([this, alive = alive_, h, logged] {
    if (!*alive) return;
    HandledHit done{h.hit, {}, h.scanned, logged, {}};
    if (h.hit.zone) {
      const AllergenSensorConfig* c = sensor_config(h.hit.sensor);
      done.decision = tasks_.on_hit({*h.hit.zone, h.hit.material, h.hit.score, h.hit.time,
                                     h.hit.sensor, h.hit.robot, c ? c->priority : std::nullopt,
                                     c ? c->deadline : std::nullopt});
    } else {
      done.decision.error = "the hit has no zone (robot not in a zone); alert only";
    }
    done.queued = std::chrono::steady_clock::now();
    if (done.decision.outcome == AllergenOutcome::Failed) {
      log(fmt::format("{}: no allergen task: {}", h.hit.sensor, done.decision.error));
    }
    if (observer_) observer_(done);
  });
}

}  // namespace roboclean::daemon
