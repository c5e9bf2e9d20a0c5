#include "daemon/scenario/scenario_runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/virtual_executor.hpp"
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

}  // namespace

Result<ScenarioResult> run_scenario(const Scenario& s, const RunOptions& options) {
  auto strategy = make_strategy(options.strategy.value_or(s.strategy));
  if (!strategy) return std::unexpected(strategy.error());
  const Duration step = seconds(s.seconds_per_step);
  const TimePoint start = day_start() + seconds(s.start_seconds);
  auto step_of = [&](TimePoint t) { return (t - start).count() / step.count(); };

  VirtualExecutor executor(start);
  InProcessBus bus(executor);
  sim::SimulatorConfig sim_config = s.simulator;
  sim_config.seed = s.seed;
  sim::SimulatorBackend backend(executor, std::make_unique<sim::SimWorld>(s.map, sim_config), step);
  AllocatorConfig config;
  config.seed = s.seed;
  config.grid = &backend.world().grid();
  config.agent.poll_interval = step;
  config.agent.bid_timeout = step;
  config.agent.step = step;
  config.agent.tie_break = s.tie_break;
  config.auction_log_size = SIZE_MAX;
  AllocatorAgent allocator(executor, backend, bus, std::move(*strategy), config, s.zones);

  ScenarioResult result;
  result.strategy = std::string(allocator.strategy().name());
  struct AuctionSteps final : FleetObserver {
    std::vector<int64_t>* steps;
    std::function<int64_t(TimePoint)> step_of;
    void on_auction_closed(const AuctionRecord& a) override { steps->push_back(step_of(a.closed)); }
  } observer;
  observer.steps = &result.auction_steps;
  observer.step_of = step_of;
  allocator.add_observer(&observer);

  // Tasks sent together (same step) reach the queue together, as the paper's task list does, so
  // the first auction already sees them in priority order.
  std::map<int64_t, std::vector<const ScenarioTask*>> batches;
  for (const ScenarioTask& t : s.tasks)
    batches[t.at].push_back(&t);
  for (const auto& [at, batch] : batches) {
    executor.schedule_at(start + step * at, [&allocator, batch = batch, start, step] {
      for (const ScenarioTask* t : batch) {
        TaskRequest r;
        r.id = t->id;
        r.zone = t->zone;
        r.priority = t->priority;
        r.deadline = start + step * t->deadline_step;
        r.origin = TaskOrigin::Operator;
        (void)allocator.submit(r);
      }
    });
  }
  for (const Fault& f : s.faults) {
    executor.schedule_at(start + step * f.at, [&backend, &f] { inject(backend.world(), f); });
  }
  int64_t last_arrival = 0;
  for (const auto& t : s.tasks)
    last_arrival = std::max(last_arrival, t.at);

  backend.start();
  allocator.start();
  executor.run_for(Duration(0));

  int64_t limit = options.until == Until::Step ? options.step : options.max_steps;
  uint64_t auctions_seen = allocator.auctions_held();
  for (int64_t now = 0; now < limit;) {
    executor.run_for(step);
    now = step_of(executor.now());
    if (now < last_arrival) continue;
    auto tasks = allocator.tasks();
    if (options.until == Until::AllDone &&
        std::all_of(tasks.begin(), tasks.end(), [](auto& r) { return is_final(r.task.state); })) {
      break;
    }
    if (options.until == Until::Allocated) {
      bool busy = std::any_of(tasks.begin(), tasks.end(),
                              [](auto& r) { return r.task.state == TaskState::Announced; });
      bool waiting = std::any_of(tasks.begin(), tasks.end(),
                                 [](auto& r) { return r.task.state == TaskState::Queued; });
      // Done when nothing waits, or what waits was not announced again for a whole step.
      if (!busy && (!waiting || allocator.auctions_held() == auctions_seen)) break;
      auctions_seen = allocator.auctions_held();
    }
  }
  int64_t end = step_of(executor.now());

  result.auctions = allocator.recent_auctions(SIZE_MAX);
  std::map<TaskId, TaskRecord> records;
  for (auto& r : allocator.tasks())
    records.emplace(r.task.id, r);
  Totals& totals = result.totals;
  totals.steps = end;
  for (const ScenarioTask& spec : s.tasks) {
    TaskOutcome o;
    o.spec = spec;
    auto it = records.find(spec.id);
    if (it != records.end()) {
      const TaskRecord& r = it->second;
      o.state = r.task.state;
      o.robot = r.robot;
      o.auctions = r.auctions;
      if (r.started) o.start = step_of(*r.started);
      if (r.finished && r.task.state == TaskState::Done) o.finish = step_of(*r.finished);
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
    result.tasks.push_back(o);
  }
  int64_t busy = 0;
  for (RobotId r = 1; r <= RobotId(backend.world().robot_count()); ++r) {
    totals.travel += backend.world().stats(r).travel_cells;
    busy += backend.world().stats(r).busy_steps;
  }
  if (end > 0) {
    totals.utilisation = double(busy) / (double(backend.world().robot_count()) * double(end));
  }
  totals.messages = bus.delivered();
  allocator.remove_observer(&observer);
  allocator.shutdown(false);
  backend.stop(Duration{0}, [] {});
  return result;
}

}  // namespace roboclean::scenario
