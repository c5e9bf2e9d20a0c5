// Issue 5's figure through the real wiring: from the scan that completes an allergen hit (read
// off the emulated sensor over a pty) to the allergen task being queued in the allocator, i.e.
// classify -> detector -> allergen log (fsync) -> post() -> RealExecutor -> AllergenTasks ->
// AllocatorAgent::submit. Manual time = that latency; counters split it at the log.
//  - BM_ScanToQueuedTask/0: the log in the temp directory (fsync on a real disk);
//  - BM_ScanToQueuedTask/1: the log in /dev/shm (tmpfs: fsync is free), the executor hop alone.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/clock.hpp"
#include "base/real_executor.hpp"
#include "daemon/service/allergen_pipeline.hpp"
#include "simulator_backend/simulator_backend.hpp"

namespace {

using namespace roboclean;
using std::chrono::milliseconds;

void BM_ScanToQueuedTask(benchmark::State& state) {
  bool tmpfs = state.range(0) == 1;
  auto dir = tmpfs ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path();
  auto log_path = (dir / ("allergen-bench-" + std::to_string(::getpid()) + ".jsonl")).string();
  auto map = parse_factory_map("4 2 1 0\nBEEE\nEEEE\n", "bench");
  RealExecutor ex;
  InProcessBus bus(ex);
  sim::SimulatorBackend backend(
      ex, std::make_unique<sim::SimWorld>(std::move(*map), sim::SimulatorConfig{}),
      std::chrono::seconds(1));
  AllocatorConfig ac;
  ac.grid = &backend.world().grid();
  AllocatorAgent allocator(ex, backend, bus, std::move(*make_strategy("paper")), ac,
                           {{1, "hopper", {}, Rect{0, 1, 4, 2}}});
  nir::AllergenSensorConfig s;
  s.name = "nir-hopper";
  s.zone = ZoneId{1};  // a fixed sensor: the hit's zone needs no robot
  s.model_path = ROBOCLEAN_SOURCE_DIR "/config/nir/allergen-model.json";
  s.emulator_library = ROBOCLEAN_SOURCE_DIR "/config/nir";
  s.scan_interval = milliseconds(0);
  service::AllergenPipelineConfig pc;
  pc.sensors = {s};
  pc.log_path = log_path;
  pc.log = [](const std::string&) {};
  SystemClock clock;
  auto pipeline = service::AllergenPipeline::create(ex, allocator, clock, pc);
  if (!pipeline) {
    state.SkipWithError(pipeline.error().message.c_str());
    return;
  }
  std::mutex m;
  std::condition_variable cv;
  std::deque<service::HandledHit> hits;
  (*pipeline)->on_hit_handled([&](const service::HandledHit& h) {
    std::lock_guard lock(m);
    hits.push_back(h);
    cv.notify_all();
  });
  backend.start();
  allocator.start();
  (*pipeline)->start();
  ex.start_thread();
  auto* emulator = (*pipeline)->emulator("nir-hopper");
  auto* station = (*pipeline)->station("nir-hopper");
  double to_log = 0, to_queue = 0;
  for (auto _ : state) {
    emulator->set_material("peanut_flour");
    std::unique_lock lock(m);
    if (!cv.wait_for(lock, std::chrono::seconds(5), [&] { return !hits.empty(); })) {
      state.SkipWithError("no hit within 5 s");
      break;
    }
    auto h = hits.front();
    hits.pop_front();
    lock.unlock();
    if (h.decision.outcome != AllergenOutcome::Submitted) {
      state.SkipWithError("hit not submitted as a task");
      break;
    }
    std::chrono::duration<double> total = h.queued - h.scanned, logged = h.logged - h.scanned;
    state.SetIterationTime(total.count());
    to_log += logged.count();
    to_queue += total.count();
    // Break the positive run and finish the task, so that the next hit is a new task.
    emulator->set_material("dust");
    ex.post([&allocator, id = *h.decision.task] { (void)allocator.cancel(id); });
    auto seen = station->counters().scans;
    while (station->counters().scans < seen + 2)
      std::this_thread::sleep_for(milliseconds(1));
  }
  state.counters["scan_to_log_us"] =
      benchmark::Counter(1e6 * to_log, benchmark::Counter::kAvgIterations);
  state.counters["log_to_task_us"] =
      benchmark::Counter(1e6 * (to_queue - to_log), benchmark::Counter::kAvgIterations);
  ex.stop();
  pipeline->reset();
  std::filesystem::remove(log_path);
}
BENCHMARK(BM_ScanToQueuedTask)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Iterations(30)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
