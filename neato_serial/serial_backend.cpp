#include "neato_serial/serial_backend.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <condition_variable>
#include <exception>
#include <thread>

#include "agents/zone.hpp"
#include "base/caught.hpp"
#include "neato_serial/console_device.hpp"
#include "neato_serial/skey.hpp"
#include "neato_serial/zone_run.hpp"

namespace roboclean::neato_serial {

// What the job thread is doing, as the agents see it.
enum class Phase { Docked, Parked, ToZone, Cleaning, ToBase, Docking, Error };

struct SerialBackend::Job {
  enum class Kind { Clean, Home } kind = Kind::Clean;
  Zone zone;
  int32_t from = 0;      // sweep cells already done
  CommandCallback done;  // answered once the robot has taken the job (or could not)
};

struct SerialBackend::Robot {
  Robot(RobotId robot, const SerialRobotConfig& c, Cell base_cell, const SerialBackendConfig& bc,
        const Clock& clock)
      : id(robot),
        config(c),
        base(base_cell),
        transport(ConsoleDevice::parse(c.device).value_or(ConsoleDevice{c.device, 0, {}}), clock),
        console(transport, clock, bc.console),
        driver(console, bc.factory_map->grid, clock, bc.drive, bc.localizer),
        navigator(driver, bc.factory_map->grid),
        name(fmt::format("robot {} ({})", robot, c.device)) {}

  const RobotId id;
  const SerialRobotConfig config;
  const Cell base;
  ConsoleTransport transport;
  Console console;
  Driver driver;        // the job thread only
  Navigator navigator;  // the job thread only
  const std::string name;
  std::string skey;  // the job thread only: read from GetVersion on the first dock

  std::mutex mutex;
  std::condition_variable wake;
  // Asked for (guarded by mutex).
  std::optional<Job> pending;
  uint64_t generation = 0;  // a new job or a stop ends the running one
  bool paused = false;
  bool quit = false;
  SteadyTime last_contact{};
  bool watchdog_held = false;
  // Reported by the job thread (guarded by mutex).
  Phase phase = Phase::Docked;
  bool busy = false;  // a job runs
  std::optional<ZoneId> zone;
  int32_t swept = 0;
  std::string error;
  std::string alert;
  std::optional<Pose2> pose;  // known: at its base at start
  bool firmware_cleaning = false;
  std::optional<bool> external_power_seen;  // at the last status read
  bool firmware_paused = false;

  std::thread thread;
};

namespace {

Cell cell_of(const Pose2& p) {
  return Cell{int32_t(std::floor(p.x / kCellMm)), int32_t(std::floor(p.y / kCellMm))};
}

std::string lower(std::string s) {
  for (char& c : s)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::Docked:
      return "docked";
    case Phase::Parked:
    case Phase::Error:
      return "stopped";
    case Phase::ToZone:
      return "to zone";
    case Phase::Cleaning:
      return "cleaning";
    case Phase::ToBase:
    case Phase::Docking:
      return "to base";
  }
  return "stopped";
}

}  // namespace

SerialBackend::SerialBackend(Executor& executor, SerialBackendConfig config, const Clock& clock)
    : executor_(executor),
      config_(std::move(config)),
      clock_(clock),
      estimator_(config_.factory_map->grid),
      in_flight_(executor),
      pool_(std::max<size_t>(2, config_.robots.size())) {
  const auto& bases = config_.factory_map->grid.bases();
  for (size_t i = 0; i < config_.robots.size(); ++i) {
    const SerialRobotConfig& c = config_.robots[i];
    Cell base = c.start.value_or(i < bases.size() ? bases[i] : Cell{});
    robots_.push_back(std::make_unique<Robot>(RobotId(i + 1), c, base, config_, clock_));
    Robot& r = *robots_.back();
    r.pose = base_pose(config_.factory_map->grid, base);
    r.last_contact = clock_.steady_now();
  }
}

SerialBackend::~SerialBackend() {
  alive_->store(false);
  for (auto& r : robots_) {
    {
      std::lock_guard g(r->mutex);
      r->quit = true;
      ++r->generation;
    }
    r->wake.notify_all();
  }
  for (auto& r : robots_)
    if (r->thread.joinable()) r->thread.join();
  pool_.stop();
}

void SerialBackend::start() {
  for (auto& r : robots_) {
    if (r->thread.joinable()) continue;
    r->thread = std::thread([this, robot = r.get()] { job_thread(*robot); });
  }
}

void SerialBackend::stop(Duration grace, StoppedCallback stopped) {
  stopped_ = true;
  in_flight_.drain(grace, std::move(stopped));
}

SerialBackend::Robot* SerialBackend::find(RobotId id) {
  if (id < 1 || size_t(id) > robots_.size()) return nullptr;
  return robots_[size_t(id - 1)].get();
}

void SerialBackend::post_result(CommandCallback done, Result<void> result) {
  if (!alive_->load()) return;
  executor_.post([alive = alive_, done = std::move(done), result = std::move(result)]() mutable {
    if (alive->load()) done(std::move(result));
  });
}

template <class T>
void SerialBackend::run(RobotId robot, std::function<void(T)> done, std::function<T(Robot&)> work) {
  done = in_flight_.track(std::move(done));
  Robot* r = find(robot);
  if (stopped_ || r == nullptr) {
    Error why = stopped_ ? Error{Errc::Offline, "the neato_serial backend is stopping"}
                         : Error{Errc::NotFound, fmt::format("no neato_serial robot {}", robot)};
    executor_.post([done = std::move(done), why]() mutable { done(T(std::unexpected(why))); });
    return;
  }
  pool_.call<T>(
      fmt::format("robot:{}", robot), executor_, alive_, "neato_serial", r->name,
      [r, work = std::move(work)] { return work(*r); }, std::move(done));
}

void SerialBackend::discover(DiscoverCallback done) {
  std::vector<RobotInfo> list;
  for (const auto& r : robots_)
    list.push_back({r->id, r->config.device, "Botvac (serial)"});
  done = in_flight_.track(std::move(done));
  executor_.post([done = std::move(done), list = std::move(list)]() mutable { done(list); });
}

// ---- status ------------------------------------------------------------------------------

Result<RobotStatus> SerialBackend::read_status(Robot& r) {
  {
    std::lock_guard g(r.mutex);
    r.last_contact = clock_.steady_now();
  }
  auto offline = [&](const Error& e) -> Result<RobotStatus> {
    if (e.code == Errc::Transport || e.code == Errc::Timeout)
      return fail(Errc::Offline, r.name + ": " + e.message);
    return std::unexpected(e);
  };
  auto charger_reply = r.console.run("GetCharger");
  if (!charger_reply) return offline(charger_reply.error());
  auto charger = parse_charger(*charger_reply);
  if (!charger) return std::unexpected(charger.error());
  auto errors_reply = r.console.run("GetErr");
  if (!errors_reply) return offline(errors_reply.error());
  auto errors = parse_errors(*errors_reply);
  if (!errors) return std::unexpected(errors.error());
  bool busy = false;
  {
    std::lock_guard g(r.mutex);
    busy = r.busy;
  }
  std::string ui_state;
  if (!busy) {
    auto state = r.console.run("GetState");
    if (!state) return offline(state.error());
    if (!state->lines.empty()) ui_state = state->lines.front();
  }

  RobotStatus s;
  s.charge = std::clamp(charger->fuel_percent, 0, 100);
  s.charging = charger->charging;
  std::lock_guard g(r.mutex);
  r.firmware_cleaning = ui_state.find("CLEANINGRUNNING") != std::string::npos ||
                        ui_state.find("CLEANINGPAUSED") != std::string::npos ||
                        ui_state.find("DOCKING") != std::string::npos;
  r.firmware_paused = ui_state.find("PAUSED") != std::string::npos;
  // The firmware drives it now: where we last had it says nothing about where it will stop.
  if (r.firmware_cleaning && !busy && !charger->external_power) r.pose.reset();
  // On its charge base (docked by the firmware, pushed there): its pose is known again. Out of
  // service stays so until someone puts it back on the base: it may not be on its own.
  const bool put_back = r.external_power_seen == false && charger->external_power;
  r.external_power_seen = charger->external_power;
  if (!busy && charger->external_power &&
      (r.phase == Phase::Error ? put_back : r.phase != Phase::Docked || !r.pose)) {
    r.phase = Phase::Docked;
    r.error.clear();
    r.pose = base_pose(config_.factory_map->grid, r.base);
  }
  s.docked = charger->external_power && !busy;
  s.alert = r.alert;
  s.zone = r.zone;
  if (r.zone) s.swept = r.swept;
  switch (r.phase) {
    case Phase::Docked:
    case Phase::Parked:
      s.state = RobotState::Idle;
      break;
    case Phase::ToZone:
    case Phase::Cleaning:
      s.state = RobotState::Busy;
      s.action = RobotAction::MapCleaning;
      break;
    case Phase::ToBase:
    case Phase::Docking:
      s.state = RobotState::Busy;
      s.action = RobotAction::Docking;
      break;
    case Phase::Error:
      s.state = RobotState::Error;
      s.error = r.error;
      break;
  }
  if (!busy && r.firmware_cleaning) {
    // The robot's own clean (its button, its schedule): reported, not ours to sweep.
    s.state = r.firmware_paused ? RobotState::Paused : RobotState::Busy;
    s.action = ui_state.find("SPOT") != std::string::npos      ? RobotAction::SpotCleaning
               : ui_state.find("DOCKING") != std::string::npos ? RobotAction::Docking
                                                               : RobotAction::HouseCleaning;
    s.zone.reset();
    s.swept.reset();
  }
  if (busy && r.paused) s.state = RobotState::Paused;
  if (errors->error && s.state != RobotState::Error) {
    s.state = RobotState::Error;
    s.error = lower(errors->error->name.empty() ? std::to_string(errors->error->code)
                                                : errors->error->name);
  }
  s.commands = commands_for(s);
  return s;
}

void SerialBackend::query_status(RobotId robot, StatusCallback done) {
  run<Result<RobotStatus>>(robot, std::move(done), [this](Robot& r) { return read_status(r); });
}

// ---- commands ------------------------------------------------------------------------------

void SerialBackend::request(RobotId robot, Job job) {
  job.done = in_flight_.track(std::move(job.done));
  Robot* r = find(robot);
  Result<void> refused;
  if (stopped_ || r == nullptr) {
    refused = stopped_ ? fail(Errc::Offline, "the neato_serial backend is stopping")
                       : fail(Errc::NotFound, fmt::format("no neato_serial robot {}", robot));
  } else {
    std::lock_guard g(r->mutex);
    if (r->phase == Phase::Error) {
      refused = fail(Errc::Rejected, fmt::format("{}: {}", r->name, r->error));
    } else if (!r->busy && r->firmware_cleaning) {
      refused = fail(Errc::Rejected, r->name + ": it is running its own clean: stop it first");
    } else if (job.kind == Job::Kind::Home && r->phase == Phase::Docked && !r->busy) {
      refused = fail(Errc::Rejected, r->name + ": already on its base");
    } else {
      if (r->pending && r->pending->done)
        post_result(std::exchange(r->pending->done, nullptr),
                    fail(Errc::Rejected, r->name + ": replaced by a newer command"));
      r->pending = std::move(job);
      ++r->generation;
      r->paused = false;
      r->wake.notify_all();
      return;
    }
  }
  post_result(std::move(job.done), std::move(refused));
}

void SerialBackend::clean_zone(RobotId robot, const Zone& zone, CommandCallback done) {
  request(robot, Job{Job::Kind::Clean, zone, 0, std::move(done)});
}

void SerialBackend::resume_zone(RobotId robot, const Zone& zone, int32_t swept,
                                CommandCallback done) {
  request(robot, Job{Job::Kind::Clean, zone, swept, std::move(done)});
}

void SerialBackend::send_to_base(RobotId robot, CommandCallback done) {
  request(robot, Job{Job::Kind::Home, {}, 0, std::move(done)});
}

Result<void> SerialBackend::firmware_command(Robot& r, const std::vector<std::string>& commands) {
  for (const std::string& c : commands) {
    auto reply = r.console.run(c);
    if (!reply) return std::unexpected(reply.error());
    if (!reply->lines.empty())
      return fail(Errc::Rejected, fmt::format("{}: {}: {}", r.name, c, reply->lines.front()));
  }
  return {};
}

void SerialBackend::stop_cleaning(RobotId robot, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [this](Robot& r) -> Result<void> {
    std::unique_lock g(r.mutex);
    if (r.busy || r.pending) {
      r.pending.reset();
      r.paused = false;
      ++r.generation;
      r.wake.notify_all();
      return {};
    }
    const bool firmware = r.firmware_cleaning, paused = r.firmware_paused;
    g.unlock();
    if (!firmware) return fail(Errc::Rejected, r.name + ": not cleaning");
    // The first Clean Stop pauses the firmware's clean, the second ends it.
    return paused ? firmware_command(r, {"Clean Stop"})
                  : firmware_command(r, {"Clean Stop", "Clean Stop"});
  });
}

void SerialBackend::pause(RobotId robot, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [this](Robot& r) -> Result<void> {
    std::unique_lock g(r.mutex);
    if (r.busy) {
      r.paused = true;
      return {};
    }
    const bool firmware = r.firmware_cleaning && !r.firmware_paused;
    g.unlock();
    if (!firmware) return fail(Errc::Rejected, r.name + ": nothing to pause");
    return firmware_command(r, {"Clean Stop"});
  });
}

void SerialBackend::resume(RobotId robot, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [this](Robot& r) -> Result<void> {
    std::unique_lock g(r.mutex);
    if (r.busy) {
      if (!r.paused) return fail(Errc::Rejected, r.name + ": not paused");
      r.paused = false;
      return {};
    }
    const bool firmware = r.firmware_cleaning && r.firmware_paused;
    g.unlock();
    if (!firmware) return fail(Errc::Rejected, r.name + ": not paused");
    return firmware_command(r, {"Clean"});
  });
}

void SerialBackend::find_me(RobotId robot, CommandCallback done) {
  run<Result<void>>(robot, std::move(done),
                    [this](Robot& r) { return firmware_command(r, {"PlaySound SoundID 20"}); });
}

void SerialBackend::bin_emptied(RobotId robot, CommandCallback done) {
  run<Result<void>>(robot, std::move(done), [](Robot& r) -> Result<void> {
    auto reply = r.console.run("GetErr");
    if (!reply) return std::unexpected(reply.error());
    auto errors = parse_errors(*reply);
    if (!errors) return std::unexpected(errors.error());
    for (const auto& f : {errors->error, errors->alert}) {
      if (f && f->name.find("DUST_BIN") != std::string::npos)
        return fail(Errc::Rejected,
                    fmt::format("{}: it still reports {}: seat the bin firmly", r.name, f->name));
    }
    return {};
  });
}

// ---- the job thread --------------------------------------------------------------------------

void SerialBackend::job_thread(Robot& r) {
  for (;;) {
    Job job;
    uint64_t generation = 0;
    {
      std::unique_lock g(r.mutex);
      r.wake.wait(g, [&] { return r.quit || r.pending; });
      if (r.quit) break;
      job = std::move(*r.pending);
      r.pending.reset();
      generation = r.generation;
      r.busy = true;
    }
    try {
      run_job(r, job, generation);
    } catch (const std::exception& e) {
      count_caught("neato_serial");
      spdlog::error("neato_serial: {}: the run failed with an exception: {}", r.name, e.what());
      std::lock_guard g(r.mutex);
      r.phase = Phase::Error;
      r.error = std::string("internal error: ") + e.what();
    } catch (...) {
      count_caught("neato_serial");
      spdlog::error("neato_serial: {}: the run failed with an unknown exception", r.name);
      std::lock_guard g(r.mutex);
      r.phase = Phase::Error;
      r.error = "internal error";
    }
    bool next = false;
    {
      std::lock_guard g(r.mutex);
      next = r.pending.has_value() && !r.quit;
    }
    // Between jobs the robot is the firmware's: it charges, its buttons work. Not when the
    // next job is already waiting.
    if (!next && r.driver.in_control()) {
      if (auto ok = r.driver.release(); !ok)
        spdlog::warn("neato_serial: {}: not handed back to its firmware: {}", r.name,
                     ok.error().message);
    }
    std::lock_guard g(r.mutex);
    r.busy = false;
    if (job.done)
      post_result(std::exchange(job.done, nullptr), fail(Errc::Rejected, r.name + ": stopped"));
  }
  if (r.driver.in_control()) (void)r.driver.release();
}

// What a refused start says about where the robot was taken to be: on its base (as configured,
// or docked since), or where our last run left it (a failed dock, a stop).
std::string SerialBackend::where_it_should_be(const Robot& r, Pose2 known) const {
  const Pose2 base = base_pose(config_.factory_map->grid, r.base);
  if (std::hypot(known.x - base.x, known.y - base.y) < kCellMm / 2)
    return fmt::format(": is the robot on its base at ({}, {})?", r.base.x, r.base.y);
  return ": it is no longer where our last run left it (moved by hand, or by its firmware "
         "looking for its base): put it on its base";
}

void SerialBackend::run_job(Robot& r, Job& job, uint64_t generation) {
  Driver::Check check = [&]() -> Go {
    std::lock_guard g(r.mutex);
    r.pose = r.driver.pose();
    if (r.quit || r.generation != generation) return Go::Quit;
    if (r.paused) return Go::Hold;
    const bool silent = clock_.steady_now() - r.last_contact > config_.watchdog;
    if (silent != r.watchdog_held) {
      r.watchdog_held = silent;
      if (silent)
        spdlog::warn(
            "neato_serial: {}: no status read for {} s: wheels disabled until its agent "
            "is back",
            r.name, config_.watchdog.count() / 1000);
    }
    return silent ? Go::Hold : Go::On;
  };
  if (!r.driver.in_control()) {
    std::optional<Pose2> known;
    {
      std::lock_guard g(r.mutex);
      known = r.pose;
    }
    if (!known) {
      post_result(std::exchange(job.done, nullptr),
                  fail(Errc::Rejected, r.name + ": its position is unknown: put it on its base"));
      return;
    }
    if (auto ok = r.driver.take_control(*known); !ok) {
      Error why = ok.error();
      if (why.code == Errc::Rejected) {
        if (r.driver.start_misfit()) why.message += where_it_should_be(r, *known);
        std::lock_guard g(r.mutex);
        r.phase = Phase::Error;
        r.error = why.message;
        r.pose.reset();
      }
      spdlog::error("neato_serial: {}: {}", r.name, why.message);
      (void)r.driver.release();
      post_result(std::exchange(job.done, nullptr), std::unexpected(why));
      return;
    }
  }
  post_result(std::exchange(job.done, nullptr), {});
  if (job.kind == Job::Kind::Clean) {
    run_clean(r, job, check);
  } else {
    go_home(r, check);
  }
}

void SerialBackend::run_clean(Robot& r, Job& job, const Driver::Check& check) {
  {
    std::lock_guard g(r.mutex);
    r.phase = Phase::ToZone;
    r.zone = job.zone.id;
    r.swept = job.from;
    r.alert.clear();
  }
  auto report = r.navigator.sweep(job.zone.rect, job.from, check, [&](int32_t swept) {
    std::lock_guard g(r.mutex);
    r.phase = Phase::Cleaning;
    r.swept = swept;
  });
  auto end_run = [&](Phase phase, const std::string& alert, const std::string& error) {
    std::lock_guard g(r.mutex);
    r.phase = phase;
    r.alert = alert;
    r.error = error;
    if (phase == Phase::Error) r.pose.reset();
  };
  if (!report) {
    spdlog::error("neato_serial: {}: zone {}: {}", r.name, job.zone.id, report.error().message);
    end_run(Phase::Parked, kAlertRunIncomplete, "");
    return;
  }
  for (const Cell& c : report->skipped) {
    const bool drop = std::ranges::find(report->drops, c) != report->drops.end();
    spdlog::warn("neato_serial: {}: zone {}: cell ({}, {}) {} and skipped", r.name, job.zone.id,
                 c.x, c.y, drop ? "has a drop in the floor (cliff sensors)" : "was blocked");
  }
  if (report->end != Arrival::Arrived && report->end != Arrival::Held)
    spdlog::warn("neato_serial: {}: zone {}: the run ended: {}", r.name, job.zone.id, report->why);
  switch (report->end) {
    case Arrival::Arrived:
      spdlog::info("neato_serial: {}: zone {} swept, {} cells skipped", r.name, job.zone.id,
                   report->skipped.size());
      {
        std::lock_guard g(r.mutex);
        r.alert = kAlertRunCompleted;
      }
      go_home(r, check);
      return;
    case Arrival::Held:
      end_run(Phase::Parked, kAlertRunIncomplete, "");  // a stop, or a newer job
      return;
    case Arrival::Lifted:
      end_run(
          Phase::Error, kAlertRunIncomplete,
          fmt::format("lifted (a wheel dropped) in zone {}: put it back on its base", job.zone.id));
      return;
    case Arrival::Lost:
      end_run(Phase::Error, kAlertRunIncomplete,
              fmt::format("localisation lost in zone {}: stopped; put it back on its base",
                          job.zone.id));
      return;
    case Arrival::Blocked:
    case Arrival::Cliff:  // the navigator goes around drops: only a blocked end reaches here
      end_run(Phase::Parked, kAlertRunIncomplete, "");
      return;
  }
}

void SerialBackend::go_home(Robot& r, const Driver::Check& check) {
  const Grid& grid = config_.factory_map->grid;
  {
    std::lock_guard g(r.mutex);
    r.phase = Phase::ToBase;
  }
  auto report = r.navigator.drive_to(base_exit(grid, r.base), check);
  if (report && report->end == Arrival::Arrived) {
    // Facing away from the base: the firmware docks rear first.
    auto turned = r.driver.turn_to(base_pose(grid, r.base).theta, check);
    if (turned && *turned == Arrival::Arrived) {
      if (auto docked = dock(r, check); !docked)
        spdlog::warn("neato_serial: {}: parked next to its base: {}", r.name,
                     docked.error().message);
      return;
    }
  }
  std::lock_guard g(r.mutex);
  if (!report) {
    r.phase = Phase::Parked;
    spdlog::error("neato_serial: {}: not home: {}", r.name, report.error().message);
  } else if (report->end == Arrival::Lifted || report->end == Arrival::Lost) {
    r.phase = Phase::Error;
    r.error = report->end == Arrival::Lost
                  ? "localisation lost on the way home: stopped; put it back on its base"
                  : "lifted (a wheel dropped) on the way home: put it back on its base";
    r.pose.reset();
  } else {
    r.phase = Phase::Parked;
    if (report->end != Arrival::Held)
      spdlog::warn("neato_serial: {}: not home: {}", r.name, report->why);
  }
}

// From the cell in front of the base: the firmware's SEND_TO_BASE, then the charge contacts.
Result<void> SerialBackend::dock(Robot& r, const Driver::Check& check) {
  auto parked = [&](Error why) -> Result<void> {
    std::lock_guard g(r.mutex);
    r.phase = Phase::Parked;
    return std::unexpected(why);
  };
  if (r.skey.empty()) {
    auto version = r.console.run("GetVersion");
    if (!version) return parked(version.error());
    auto v = parse_version(*version);
    if (!v) return parked(v.error());
    r.skey = set_event_key(v->serial_mac).value_or("");
    if (r.skey.empty())
      return parked({Errc::Unsupported, "GetVersion gives no serial MAC for SetEvent's key"});
  }
  if (auto ok = r.driver.release(); !ok) return parked(ok.error());
  auto sent = r.console.run("SetEvent event UIMGR_EVENT_SMARTAPP_SEND_TO_BASE SKey " + r.skey);
  if (!sent) return parked(sent.error());
  if (!sent->lines.empty()) return parked({Errc::Rejected, "SetEvent: " + sent->lines.front()});
  {
    std::lock_guard g(r.mutex);
    r.phase = Phase::Docking;
  }
  const SteadyTime until = clock_.steady_now() + config_.dock_wait;
  while (clock_.steady_now() < until) {
    if (check() == Go::Quit) return parked({Errc::Rejected, "docking given up for a newer job"});
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    auto reply = r.console.run("GetCharger");
    if (!reply) continue;
    auto charger = parse_charger(*reply);
    if (charger && charger->external_power) {
      std::lock_guard g(r.mutex);
      r.phase = Phase::Docked;
      r.pose = base_pose(config_.factory_map->grid, r.base);
      return {};
    }
  }
  return parked({Errc::Timeout, fmt::format("not on its charge contacts after {} s of "
                                            "SEND_TO_BASE",
                                            config_.dock_wait.count() / 1000)});
}

// ---- estimates and the floor ---------------------------------------------------------------

Result<Estimate> SerialBackend::estimate(RobotId robot, const Zone& zone) {
  Robot* r = find(robot);
  if (r == nullptr) return fail(Errc::NotFound, fmt::format("no neato_serial robot {}", robot));
  // From its start cell, home to it afterwards (the paper's MoveTime and CleanTime).
  const auto& bases = config_.factory_map->grid.bases();
  auto at = std::find(bases.begin(), bases.end(), r->base);
  const size_t index = at != bases.end() ? size_t(at - bases.begin()) : size_t(robot - 1);
  if (index >= bases.size())
    return fail(Errc::Invalid, fmt::format("{}: no base on the map for it", r->name));
  return estimator_.estimate(r->base, index, zone.rect);
}

std::optional<int64_t> SerialBackend::travel_from_here(RobotId robot, const Zone& zone) {
  Robot* r = find(robot);
  if (r == nullptr) return std::nullopt;
  std::optional<Pose2> pose;
  {
    std::lock_guard g(r->mutex);
    pose = r->pose;
  }
  auto entry = first_free_cell(config_.factory_map->grid, zone.rect);
  if (!pose || !entry) return std::nullopt;
  RouteFinder routes(config_.factory_map->grid);
  auto d = routes.distance(cell_of(*pose), *entry);
  return d ? std::optional<int64_t>(*d) : std::nullopt;
}

std::vector<FloorView::RobotSpot> SerialBackend::robot_spots() const {
  std::vector<RobotSpot> out;
  for (const auto& r : robots_) {
    std::lock_guard g(r->mutex);
    if (!r->pose) continue;
    RobotSpot s;
    s.robot = r->id;
    s.cell = cell_of(*r->pose);
    s.phase = phase_name(r->phase);
    if (r->phase == Phase::Cleaning) s.zone = r->zone;
    out.push_back(s);
  }
  return out;
}

FloorView::Layers SerialBackend::layers(Duration) const {
  Layers l;
  l.width = config_.factory_map->grid.width();
  l.height = config_.factory_map->grid.height();
  l.cleaned.assign(size_t(l.width) * size_t(l.height), 0);
  return l;
}

}  // namespace roboclean::neato_serial
