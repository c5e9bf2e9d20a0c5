// Core figures of issues 2 and 3: a 1000x1000 factory with 200 robots (estimates, an hour of
// simulation) and the contract net at scale (10,000 tasks among 1,000 robots, one auction among
// 100). Peak memory is reported as the counter `peak_rss_mb` (getrusage, whole process so far).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/virtual_executor.hpp"
#include "simulator_backend/simulator_backend.hpp"

namespace roboclean {
namespace {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

// A W x H hall with conveyor lines every 20 rows (gaps every 50 cells) and `robots` bases
// spread along the top row.
std::string factory_text(int w, int h, int robots) {
  std::string text =
      std::to_string(w) + " " + std::to_string(h) + " " + std::to_string(robots) + " 0\n";
  text.reserve(text.size() + size_t(w + 1) * size_t(h));
  int spacing = w / robots;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      char c = 'E';
      if (y == 0 && x % spacing == 0 && x / spacing < robots) c = 'B';
      if (y > 0 && y % 20 == 0 && x % 50 > 2) c = 'O';
      text += c;
    }
    text += '\n';
  }
  return text;
}

std::vector<Zone> zones_on(int w, int h, int count) {
  std::vector<Zone> zones;
  for (int i = 0; i < count; ++i) {
    int x = (i * 97) % (w - 12), y = 1 + (i * 53) % (h - 20);
    if (y % 20 == 0) ++y;
    zones.push_back({i + 1, "z" + std::to_string(i + 1), {}, Rect{x, y, x + 10, y + 6}});
  }
  return zones;
}

void BM_LoadMap1000x1000(benchmark::State& state) {
  std::string text = factory_text(1000, 1000, 200);
  for (auto _ : state) {
    auto map = parse_factory_map(text, "bench.map");
    benchmark::DoNotOptimize(map);
  }
  state.counters["peak_rss_mb"] = peak_rss_mb();
}
BENCHMARK(BM_LoadMap1000x1000)->Unit(benchmark::kMillisecond);

// 200 robots x 100 zones, answered after the map (and its zones) are known: the first pass
// fills the per-zone tables (one search per zone), later passes are look-ups.
void BM_Estimates200RobotsBy100Zones(benchmark::State& state) {
  auto map = parse_factory_map(factory_text(1000, 1000, 200), "bench.map");
  Estimator estimator(map->grid);
  auto zones = zones_on(1000, 1000, 100);
  int64_t sum = 0;
  for (const Zone& z : zones)
    sum += estimator.base_to_zone(0, z.rect).value_or(0);  // prepare
  for (auto _ : state) {
    for (size_t r = 0; r < 200; ++r) {
      for (const Zone& z : zones) {
        sum += estimator.estimate(map->grid.bases()[r], r, z.rect)->move;
      }
    }
  }
  benchmark::DoNotOptimize(sum);
  state.counters["pairs"] = 200 * 100;
  state.counters["peak_rss_mb"] = peak_rss_mb();
}
BENCHMARK(BM_Estimates200RobotsBy100Zones)->Unit(benchmark::kMillisecond);

void BM_PrepareEstimates100Zones(benchmark::State& state) {
  auto map = parse_factory_map(factory_text(1000, 1000, 200), "bench.map");
  auto zones = zones_on(1000, 1000, 100);
  for (auto _ : state) {
    Estimator estimator(map->grid);
    for (const Zone& z : zones)
      benchmark::DoNotOptimize(estimator.base_to_zone(0, z.rect));
  }
  state.counters["peak_rss_mb"] = peak_rss_mb();
}
BENCHMARK(BM_PrepareEstimates100Zones)->Unit(benchmark::kMillisecond)->Iterations(1);

// The reference beside it: one plain breadth-first search over the same map from each zone's
// entry (a queue, a distance per cell, nothing reused). The preparation's time over this one's,
// in the same run, is the figure of bench/README.md.
void BM_PlainBfs100Zones(benchmark::State& state) {
  auto map = parse_factory_map(factory_text(1000, 1000, 200), "bench.map");
  auto zones = zones_on(1000, 1000, 100);
  const Grid& grid = map->grid;
  for (auto _ : state) {
    for (const Zone& z : zones) {
      auto entry = first_free_cell(grid, z.rect);
      if (!entry) continue;
      std::vector<int32_t> dist(grid.cell_count(), -1);
      std::vector<Cell> queue{*entry};
      dist[grid.index(*entry)] = 0;
      for (size_t head = 0; head < queue.size(); ++head) {
        const Cell c = queue[head];
        for (Cell n :
             {Cell{c.x + 1, c.y}, Cell{c.x - 1, c.y}, Cell{c.x, c.y + 1}, Cell{c.x, c.y - 1}}) {
          if (!grid.passable(n) || dist[grid.index(n)] >= 0) continue;
          dist[grid.index(n)] = dist[grid.index(c)] + 1;
          queue.push_back(n);
        }
      }
      benchmark::DoNotOptimize(dist.data());
    }
  }
}
BENCHMARK(BM_PlainBfs100Zones)->Unit(benchmark::kMillisecond)->Iterations(1);

// One factory hour (3600 steps) with all 200 robots cleaning: whenever a robot is docked it is
// sent to the next zone.
void BM_SimulateOneHour200Robots(benchmark::State& state) {
  auto map = parse_factory_map(factory_text(1000, 1000, 200), "bench.map");
  auto zones = zones_on(1000, 1000, 100);
  sim::SimulatorConfig config;
  for (auto _ : state) {
    state.PauseTiming();
    sim::SimWorld world(*map, config);
    for (const Zone& z : zones)
      world.prepare_zone(z);  // loading the zones, timed separately
    state.ResumeTiming();
    size_t next = 0;
    for (int step = 0; step < 3600; ++step) {
      if (step % 60 == 0) {
        for (RobotId r = 1; r <= 200; ++r) {
          if (world.phase(r) == sim::SimWorld::Phase::Docked) {
            (void)world.clean_zone(r, zones[next++ % zones.size()]);
          }
        }
      }
      world.step();
    }
    benchmark::DoNotOptimize(world.stats(1).cleaned_cells);
  }
  state.counters["peak_rss_mb"] = peak_rss_mb();
}
BENCHMARK(BM_SimulateOneHour200Robots)->Unit(benchmark::kMillisecond)->Iterations(1);

// The full contract net with every bid a message: `tasks` tasks among `robots` robots, all
// submitted at once, run until every task is allocated.
void allocate(benchmark::State& state, int robots, int tasks, const char* strategy) {
  int w = std::max(200, robots * 2), h = 100;
  auto map = parse_factory_map(factory_text(w, h, robots), "bench.map");
  auto zones = zones_on(w, h, 100);
  uint64_t messages = 0;
  for (auto _ : state) {
    state.PauseTiming();
    VirtualExecutor ex;
    InProcessBus bus(ex);
    sim::SimulatorBackend backend(ex, std::make_unique<sim::SimWorld>(*map, sim::SimulatorConfig{}),
                                  std::chrono::seconds(1));
    for (const Zone& z : zones)
      backend.world().prepare_zone(z);  // loading the zones
    AllocatorConfig config;
    config.agent.poll_interval = std::chrono::hours(1);
    AllocatorAgent allocator(ex, backend, bus, *make_strategy(strategy), config, zones);
    allocator.start();
    ex.run_for(Duration(0));  // robots discovered and polled once
    state.ResumeTiming();
    for (int i = 0; i < tasks; ++i) {
      TaskRequest r;
      r.zone = ZoneId(1 + i % 100);
      r.deadline = ex.now() + std::chrono::hours(8);
      r.priority = 1 + i % 3;
      (void)allocator.submit(r);
    }
    ex.run_for(Duration(0));
    state.PauseTiming();
    if (allocator.auctions_held() != uint64_t(tasks)) state.SkipWithError("not all allocated");
    messages = bus.delivered();
    state.ResumeTiming();
  }
  state.counters["messages"] = double(messages);
  state.counters["peak_rss_mb"] = peak_rss_mb();
}

void BM_Allocate10000TasksAmong1000Robots(benchmark::State& state) {
  allocate(state, 1000, 10000, "paper");
}
BENCHMARK(BM_Allocate10000TasksAmong1000Robots)->Unit(benchmark::kMillisecond)->Iterations(1);

// The reference beside it: the same 10,000 auctions among 1,000 robots with nothing but the
// arithmetic, no messages and no agents: a table of route lengths per robot and zone, a bid
// of (route + clean time) x queue length per robot, the lowest wins and its queue grows.
void BM_PlainAuctions10000Among1000(benchmark::State& state) {
  constexpr int kRobots = 1000, kZones = 100, kTasks = 10000;
  std::vector<int64_t> route(size_t(kRobots) * kZones), queue(kRobots);
  for (size_t i = 0; i < route.size(); ++i)
    route[i] = int64_t((i * 2654435761u) % 1000);
  for (auto _ : state) {
    std::fill(queue.begin(), queue.end(), 0);
    for (int t = 0; t < kTasks; ++t) {
      int zone = t % kZones;
      size_t best = 0;
      int64_t best_bid = INT64_MAX;
      for (size_t r = 0; r < kRobots; ++r) {
        int64_t bid = (route[r * kZones + size_t(zone)] + 60) * queue[r];
        if (bid < best_bid) best_bid = bid, best = r;
      }
      ++queue[best];
    }
    benchmark::DoNotOptimize(queue.data());
  }
}
BENCHMARK(BM_PlainAuctions10000Among1000)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_OneAuctionAmong100Robots(benchmark::State& state) {
  allocate(state, 100, 1, state.range(0) == 0 ? "paper" : "deadline");
}
BENCHMARK(BM_OneAuctionAmong100Robots)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace roboclean

BENCHMARK_MAIN();
