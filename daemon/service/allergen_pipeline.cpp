#include "daemon/service/allergen_pipeline.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "nir_sensor/station/transport_factory.hpp"

namespace roboclean::service {
namespace {

// The alert's evidence: the spectrum as the classifier got it (absorbance on the sensor's
// grid, rounded: a plot and an audit need no more) and the class limits it was held to.
std::string evidence_json(const nir::StationHit& h) {
  auto rounded = [](const std::vector<double>& v, double scale) {
    nlohmann::json out = nlohmann::json::array();
    for (double x : v)
      out.push_back(std::isfinite(x) ? std::round(x * scale) / scale : 0.0);
    return out;
  };
  const nir::Classification& c = h.classification;
  nlohmann::json e = {{"wavelengths_nm", rounded(h.absorbance.wavelengths_nm, 100)},
                      {"absorbance", rounded(h.absorbance.values, 1e5)},
                      {"label", c.label},
                      {"score", c.score},
                      {"distance", c.distance},
                      {"q_residual", c.q_residual},
                      {"statistic", c.statistic},
                      {"limit", c.limit},
                      {"unknown", c.unknown}};
  if (h.limits) {
    e["distance_limit"] = h.limits->distance_limit;
    e["q_limit"] = h.limits->q_limit;
  }
  return e.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

AllergenPipeline::AllergenPipeline(Executor& executor, FleetControl& fleet,
                                   AllergenPipelineConfig config, nir::AllergenLog log,
                                   FloorView* floor)
    : executor_(executor),
      fleet_(fleet),
      config_(std::move(config)),
      floor_(floor),
      log_(std::move(log)),
      tasks_(fleet, AllergenTaskConfig{config_.priority, config_.deadline}, config_.submit,
             config_.containment) {}

Result<std::unique_ptr<AllergenPipeline>> AllergenPipeline::create(Executor& executor,
                                                                   FleetControl& fleet,
                                                                   const Clock& clock,
                                                                   AllergenPipelineConfig config,
                                                                   FloorView* floor) {
  auto log = nir::AllergenLog::open(config.log_path);
  if (!log) return std::unexpected(log.error());
  std::unique_ptr<AllergenPipeline> p(
      new AllergenPipeline(executor, fleet, std::move(config), std::move(*log), floor));
  std::map<std::string, std::shared_ptr<const nir::AllergenModel>> models;  // one per file
  std::set<std::string> names;
  for (const nir::AllergenSensorConfig& c : p->config_.sensors) {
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
    if (c.transport == nir::SensorTransport::Emulated) {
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
    auto link = nir::make_sensor_link(c, s.server ? s.server->path() : std::string(), clock);
    if (!link) return std::unexpected(where(link.error()));
    nir::ZoneSource zone;
    if (c.robot) {
      zone = [self = p.get(), robot = *c.robot] { return self->robot_zone(robot); };
    }
    s.station =
        std::make_unique<nir::SensorStation>(nir::make_station_config(c), std::move(*link), clock,
                                             model, std::move(white), std::move(zone));
    s.station->on_hit([self = p.get()](const nir::StationHit& h) { self->handle_hit(h); });
    s.station->on_log([self = p.get()](const std::string& line) { self->log(line); });
    p->sensors_.push_back(std::move(s));
  }
  if (floor) {
    floor->on_cell_cleaned(
        [self = p.get()](const FloorView::CleanedCell& c) { self->on_cell_cleaned(c); });
  }
  fleet.add_observer(p.get());
  return p;
}

AllergenPipeline::~AllergenPipeline() {
  stop();
  *alive_ = false;  // hits already posted to the executor find us gone
  if (floor_) floor_->on_cell_cleaned({});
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

std::vector<api::SensorStatus> AllergenPipeline::status() const {
  std::vector<api::SensorStatus> out;
  for (const Sensor& s : sensors_) {
    nir::StationCounters c = s.station->counters();
    api::SensorStatus st{s.config.name, s.station->describe(), c.scans,  c.references, c.rejected,
                         c.unknown,     c.positives,           c.errors, c.hits,       c.labels};
    st.warm_up_ms = s.station->config().warm_up.count();
    st.warming_up = c.warming_up;
    st.warm_up_remaining_ms = c.warm_up_remaining.count();
    st.white_refused = c.white_refused;
    st.drift_rereferences = c.drift_rereferences;
    out.push_back(std::move(st));
  }
  return out;
}

nir::NironeEmulator* AllergenPipeline::emulator(const std::string& sensor) {
  for (Sensor& s : sensors_) {
    if (s.config.name == sensor) return s.emulator.get();
  }
  return nullptr;
}

const nir::AllergenSensorConfig* AllergenPipeline::sensor_config(const std::string& sensor) const {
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

void AllergenPipeline::on_cell_cleaned(const FloorView::CleanedCell& cell) {
  show_material(cell.robot, cell.material.empty() ? config_.floor_material : cell.material);
  if (!cell.material.empty()) material_cell_[cell.robot] = cell.cell;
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
  // Off the powder: no run, or a new one (a task done, suspended or resumed) that starts from
  // where the robot stands, not on the cell the last material was seen on.
  auto& last = last_run_[robot.id];
  bool new_run = last != robot.running;
  last = robot.running;
  if ((!zone || new_run) && floor_) {
    show_material(robot.id, config_.floor_material);
    material_cell_.erase(robot.id);
  }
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
  executor_.post([this, alive = alive_, h, logged, evidence = evidence_json(h)] {
    if (!*alive) return;
    HandledHit done{h.hit, {}, evidence, h.scanned, logged, {}};
    if (h.hit.zone) {
      const nir::AllergenSensorConfig* c = sensor_config(h.hit.sensor);
      std::optional<Cell> seen;
      if (h.hit.robot) {
        if (auto it = material_cell_.find(*h.hit.robot); it != material_cell_.end()) {
          seen = it->second;
        }
      }
      done.decision = tasks_.on_hit(
          {*h.hit.zone, h.hit.material, h.hit.score, h.hit.time, h.hit.sensor, h.hit.robot, seen,
           c ? c->priority : std::nullopt, c ? c->deadline : std::nullopt});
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

}  // namespace roboclean::service
