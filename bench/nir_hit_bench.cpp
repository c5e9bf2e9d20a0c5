// Figures for issue 5: from the scan that completes an allergen hit to the task being submitted.
//  - BM_ScanOverPty: one NIRONE scan (LI cached, XM, Xm0,201, St) over a pty against the emulator.
//  - BM_HitToTask: the M-th positive classification -> AllergenHit -> AllergenLog append (fsync)
//    -> AllergenTasks::on_hit -> FleetControl::submit, on an in-memory fleet.
//  - BM_HitToTaskNoLog: the same without the log, i.e. the pure decision path.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "agents/allergen_tasks.hpp"
#include "base/clock.hpp"
#include "nir_sensor/link/allergen_detector.hpp"
#include "nir_sensor/link/emulator_server.hpp"
#include "nir_sensor/link/nirone_client.hpp"
#include "serial_link/fd_transport.hpp"
#include "tests/agents/fake_fleet.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::nir;

void BM_ScanOverPty(benchmark::State& state) {
  NironeEmulator emulator(MaterialLibrary::builtin(), {.material = "peanut_flour"});
  auto server = EmulatorServer::open_pty(emulator);
  (*server)->start();
  SystemClock clock;
  TtyTransport tty((*server)->path(), clock);
  NironeClient client(tty, clock);
  if (!client.scan()) state.SkipWithError("scan failed");
  for (auto _ : state) {
    auto s = client.scan();
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_ScanOverPty)->Unit(benchmark::kMillisecond);

void hit_to_task(benchmark::State& state, bool with_log) {
  testing::FakeFleet fleet;
  Zone z;
  z.id = 5;
  fleet.zone_list = {z};
  AllergenTasks tasks(fleet, {});
  AllergenDetector detector({.consecutive = 3});
  auto path = (std::filesystem::temp_directory_path() / "nir_hit_bench.jsonl").string();
  auto log = AllergenLog::open(path);
  ScanClassification positive{"nir-1", RobotId{1}, ZoneId{5}, "peanut_flour", 0.95, {}};
  ScanClassification negative = positive;
  negative.material = "dust";
  for (auto _ : state) {
    state.PauseTiming();
    detector.add(negative);
    detector.add(positive);
    detector.add(positive);
    if (auto p = tasks.pending(5)) fleet.change(*p, TaskState::Done);
    state.ResumeTiming();
    auto hit = detector.add(positive);  // the scan that completes the run
    if (with_log) (void)log->append(*hit);
    auto d = tasks.on_hit(
        {*hit->zone, hit->material, hit->score, hit->time, hit->sensor, hit->robot, {}, {}, {}});
    benchmark::DoNotOptimize(d);
  }
  std::filesystem::remove(path);
}
void BM_HitToTask(benchmark::State& state) {
  hit_to_task(state, true);
}
void BM_HitToTaskNoLog(benchmark::State& state) {
  hit_to_task(state, false);
}
BENCHMARK(BM_HitToTask)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HitToTaskNoLog)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
