#include "daemon/scenario/scenario_runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/virtual_executor.hpp"
#include "daemon/config/step_period.hpp"
#include "simulator_backend/simulator_backend.hpp"

namespace roboclean::scenario {
namespace {

using std::chrono::seconds;

TimePoint day_start() {
  return TimePoint{} + std::chrono::days(20000);
}  // a fixed Monday

void inject(sim::SimWorld& world, const Fault& f) {
  switch (f.kind) {
    case FaultKind::Offline:
      (void)world.set_online(f.robot, false);
      break;
    case FaultKind::Online:
      (void)world.set_online(f.robot, true);
      break;
    case FaultKind::BinFull:
      (void)world.fill_bin(f.robot);
      break;
    case FaultKind::EmptyBin:
      (void)world.empty_bin(f.robot);
      break;
    case FaultKind::BatteryLow:
      (void)world.set_charge(f.robot, f.charge);
      break;
    case FaultKind::Dirt: {
      auto material = world.material(f.material);
      for (Cell c : sweep_order(world.grid(), f.area))
        world.add_dirt(c, 5.0, material);
      break;
    }
  }
}

// Counts a virtual run in scenario steps from its start.
struct StepClock {
  TimePoint start;
  Duration step;

  TimePoint at(int64_t n) const { return start + step * n; }
  int64_t step_of(TimePoint t) const { return (t - start).count() / step.count(); }
};

AllocatorConfig allocator_config(const Scenario& s, const Grid& grid, Duration step) {
  AllocatorConfig config;
  config.seed = s.seed;
  config.grid = &grid;
  config.agent.poll_interval = step;
  config.agent.bid_timeout = step;
  config.agent.step = step;
  config.agent.tie_break = s.tie_break;
  config.agent.preempt = s.preempt;
  config.auction_log_size = SIZE_MAX;
  return config;
}

// Records the step at which each auction closed.
struct AuctionSteps final : FleetObserver {
  std::vector<int64_t>& steps;
  StepClock clock;

  AuctionSteps(std::vector<int64_t>& out, StepClock c) : steps(out), clock(c) {}
  void on_auction_closed(const AuctionRecord& a) override {
    steps.push_back(clock.step_of(a.closed));
  }
};

// Tasks sent together (same step) reach the queue together, as the paper's task list does, so
// the first auction already sees them in priority order.
// A spill: the material on its cells and, when contained, their quarantine until its task ends.
void spill(sim::SimulatorBackend& backend, const ScenarioTask& t, bool contain) {
  sim::SimWorld& world = backend.world();
  std::vector<Cell> cells = sweep_order(world.grid(), *t.spill);
  for (Cell c : cells)
    world.add_dirt(c, 5.0, world.material("peanut_flour"));
  if (contain) backend.quarantine(t.id, cells);
}

struct LiftWhenDone final : FleetObserver {
  sim::SimulatorBackend& backend;
  explicit LiftWhenDone(sim::SimulatorBackend& b) : backend(b) {}
  void on_task_changed(const TaskRecord& r) override {
    if (is_final(r.task.state)) backend.lift_quarantine(r.task.id);
  }
};

// What the figures of a spill need beyond its task record: the nearest robot's travel at the
// hit, and the step its robot reached the zone and began to sweep it.
struct SpillWatch final : FleetObserver {
  struct Spill {
    ZoneId zone = 0;
    std::optional<RobotId> robot;  // while its task runs
    std::optional<int64_t> nearest_travel;
    std::optional<int64_t> on_zone;
  };
  sim::SimWorld& world;
  std::map<TaskId, Spill> spills;

  explicit SpillWatch(sim::SimWorld& w) : world(w) {}

  void hit(const ScenarioTask& t, const Zone& zone) {
    Spill& s = spills[t.id];
    s.zone = t.zone;
    for (RobotId r = 1; r <= RobotId(world.robot_count()); ++r) {
      if (!world.online(r)) continue;
      auto travel = world.travel_from_here(r, zone);
      if (travel && (!s.nearest_travel || *travel < *s.nearest_travel)) s.nearest_travel = travel;
    }
  }
  void on_task_changed(const TaskRecord& r) override {
    auto it = spills.find(r.task.id);
    if (it == spills.end() || it->second.on_zone) return;
    it->second.robot = r.task.state == TaskState::Running ? r.robot : std::nullopt;
  }
  // Called after every step.
  void check(int64_t step) {
    for (auto& [id, s] : spills) {
      if (s.on_zone || !s.robot) continue;
      if (world.phase(*s.robot) == sim::SimWorld::Phase::Cleaning &&
          world.zone(*s.robot) == s.zone) {
        s.on_zone = step;
      }
    }
  }
};

void schedule_tasks(VirtualExecutor& executor, AllocatorAgent& allocator,
                    sim::SimulatorBackend& backend, SpillWatch& watch, const Scenario& s,
                    StepClock clock, bool contain) {
  std::map<int64_t, std::vector<const ScenarioTask*>> batches;
  for (const ScenarioTask& t : s.tasks)
    batches[t.at].push_back(&t);
  for (const auto& [at, batch] : batches) {
    executor.schedule_at(clock.at(at), [&, batch = batch, clock, contain] {
      for (const ScenarioTask* t : batch) {
        TaskRequest r;
        r.id = t->id;
        r.zone = t->zone;
        r.priority = t->priority;
        r.deadline = clock.at(t->deadline_step);
        r.origin = t->spill ? TaskOrigin::Allergen : TaskOrigin::Operator;
        if (t->spill) {
          spill(backend, *t, contain);
          auto zone = std::find_if(s.zones.begin(), s.zones.end(),
                                   [&](const Zone& z) { return z.id == t->zone; });
          if (zone != s.zones.end()) watch.hit(*t, *zone);
        }
        (void)allocator.submit(r);
      }
    });
  }
}

void schedule_faults(VirtualExecutor& executor, sim::SimulatorBackend& backend, const Scenario& s,
                     StepClock clock) {
  for (const Fault& f : s.faults) {
    executor.schedule_at(clock.at(f.at), [&backend, &f] { inject(backend.world(), f); });
  }
}

int64_t last_arrival(const Scenario& s) {
  int64_t last = 0;
  for (const auto& t : s.tasks)
    last = std::max(last, t.at);
  return last;
}

// Whether a run that waits for `until` can stop; @p auctions_seen carries the auction count from
// one step to the next.
bool reached(Until until, const AllocatorAgent& allocator, uint64_t& auctions_seen) {
  auto tasks = allocator.tasks();
  if (until == Until::AllDone &&
      std::all_of(tasks.begin(), tasks.end(), [](auto& r) { return is_final(r.task.state); })) {
    return true;
  }
  if (until == Until::Allocated) {
    bool busy = std::any_of(tasks.begin(), tasks.end(),
                            [](auto& r) { return r.task.state == TaskState::Announced; });
    bool waiting = std::any_of(tasks.begin(), tasks.end(),
                               [](auto& r) { return r.task.state == TaskState::Queued; });
    // Done when nothing waits, or what waits was not announced again for a whole step.
    if (!busy && (!waiting || allocator.auctions_held() == auctions_seen)) return true;
    auctions_seen = allocator.auctions_held();
  }
  return false;
}

// Steps the executor until the run's end condition, or its step limit; returns the last step.
int64_t run_until(VirtualExecutor& executor, const AllocatorAgent& allocator, SpillWatch& watch,
                  const RunOptions& options, StepClock clock, int64_t last_arrival) {
  int64_t limit = options.until == Until::Step ? options.step : options.max_steps;
  uint64_t auctions_seen = allocator.auctions_held();
  for (int64_t now = 0; now < limit;) {
    executor.run_for(clock.step);
    now = clock.step_of(executor.now());
    watch.check(now);
    if (now < last_arrival) continue;
    if (reached(options.until, allocator, auctions_seen)) break;
  }
  return clock.step_of(executor.now());
}

// What became of each task of the scenario by step @p end, added to @p totals.
std::vector<TaskOutcome> task_outcomes(const Scenario& s, const AllocatorAgent& allocator,
                                       const SpillWatch& watch, StepClock clock, int64_t end,
                                       Totals& totals) {
  std::map<TaskId, TaskRecord> records;
  for (auto& r : allocator.tasks())
    records.emplace(r.task.id, r);
  std::vector<TaskOutcome> out;
  for (const ScenarioTask& spec : s.tasks) {
    TaskOutcome o;
    o.spec = spec;
    auto it = records.find(spec.id);
    if (it != records.end()) {
      const TaskRecord& r = it->second;
      o.state = r.task.state;
      o.robot = r.robot;
      o.auctions = r.auctions;
      if (r.started) o.start = clock.step_of(*r.started);
      if (r.finished && r.task.state == TaskState::Done) o.finish = clock.step_of(*r.finished);
    }
    if (auto w = watch.spills.find(spec.id); w != watch.spills.end()) {
      o.on_zone = w->second.on_zone;
      o.nearest_travel = w->second.nearest_travel;
    }
    int64_t reference = o.finish.value_or(end);
    o.lateness = std::max<int64_t>(0, reference - spec.deadline_step);
    o.late = o.lateness > 0 || (!o.finish && end >= spec.deadline_step);
    if (o.state == TaskState::Done) {
      ++totals.done;
      totals.makespan = std::max(totals.makespan, *o.finish);
    } else {
      ++totals.unfinished;
    }
    totals.missed_deadlines += o.late ? 1 : 0;
    totals.total_lateness += o.lateness;
    out.push_back(o);
  }
  return out;
}

// Cells driven and the share of robot-steps spent working, over @p end steps.
void add_fleet_totals(const sim::SimWorld& world, int64_t end, Totals& totals) {
  int64_t busy = 0;
  for (RobotId r = 1; r <= RobotId(world.robot_count()); ++r) {
    totals.travel += world.stats(r).travel_cells;
    busy += world.stats(r).busy_steps;
  }
  if (end > 0) totals.utilisation = double(busy) / (double(world.robot_count()) * double(end));
  totals.traces_laid = world.traces_laid();
  totals.material_cells = world.material_cells();
  totals.quarantine_crossings = world.quarantine_crossings();
}

}  // namespace

Result<ScenarioResult> run_scenario(const Scenario& s, const RunOptions& options) {
  auto strategy = make_strategy(options.strategy.value_or(s.strategy));
  if (!strategy) return std::unexpected(strategy.error());
  const StepClock clock{day_start() + seconds(s.start_seconds),
                        config::scenario_step_period(s.seconds_per_step)};

  VirtualExecutor executor(clock.start);
  InProcessBus bus(executor);
  sim::SimulatorConfig sim_config = s.simulator;
  sim_config.seed = s.seed;
  sim::SimulatorBackend backend(executor, std::make_unique<sim::SimWorld>(s.map, sim_config),
                                clock.step);
  backend.world().set_carry_traces(true);  // spread is what scenarios measure
  AllocatorConfig config = allocator_config(s, backend.world().grid(), clock.step);
  if (options.preempt) config.agent.preempt.enabled = *options.preempt;
  if (options.preempt_min_gain) config.agent.preempt.min_gain = *options.preempt_min_gain;
  AllocatorAgent allocator(executor, backend, bus, std::move(*strategy), config, s.zones);

  ScenarioResult result;
  result.strategy = std::string(allocator.strategy().name());
  AuctionSteps observer(result.auction_steps, clock);
  allocator.add_observer(&observer);
  LiftWhenDone lift(backend);
  allocator.add_observer(&lift);
  SpillWatch watch(backend.world());
  allocator.add_observer(&watch);
  schedule_tasks(executor, allocator, backend, watch, s, clock, options.contain);
  schedule_faults(executor, backend, s, clock);

  backend.start();
  allocator.start();
  executor.run_for(Duration(0));
  const int64_t end = run_until(executor, allocator, watch, options, clock, last_arrival(s));

  result.auctions = allocator.recent_auctions(SIZE_MAX);
  result.totals.steps = end;
  result.tasks = task_outcomes(s, allocator, watch, clock, end, result.totals);
  add_fleet_totals(backend.world(), end, result.totals);
  result.totals.messages = bus.delivered();
  allocator.remove_observer(&observer);
  allocator.remove_observer(&lift);
  allocator.remove_observer(&watch);
  allocator.shutdown(false);
  backend.stop(Duration{0}, [] {});
  return result;
}

}  // namespace roboclean::scenario
