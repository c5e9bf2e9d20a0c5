// End to end: a simulated robot (real-time SimulatorBackend on a RealExecutor, 10 ms steps)
// cleans a zone whose cells carry peanut flour; its emulated NIRONE (on a pty, through the real
// NironeClient, SensorStation and the config/nir model) sees the powder; after M positives the
// hit is in the JSON-lines log and an allergen task for that zone is in the allocator, once.
#include "daemon/service/allergen_pipeline.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/clock.hpp"
#include "base/real_executor.hpp"
#include "simulator_backend/simulator_backend.hpp"
#include "tests/support/eventually.hpp"

namespace roboclean::service {
namespace {

using std::chrono::milliseconds;
using testing::eventually;
using testing::scaled;

// One robot; zone 1 (peanut) and zone 2 (sugar, the allergen-free control) side by side.
constexpr const char* kMap =
    "10 4 1 0\n"
    "BEEEEEEEEE\n"
    "EEEEEEEEEE\n"
    "EEEEEEEEEE\n"
    "EEEEEEEEEE\n";
constexpr Duration kStep{10};

class AllergenEndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    auto map = parse_factory_map(kMap, "t");
    ASSERT_TRUE(map);
    sim::SimulatorConfig sc;
    sc.dirt_per_hour_per_1000_cells = 0;
    backend_ = std::make_unique<sim::SimulatorBackend>(
        ex_, std::make_unique<sim::SimWorld>(std::move(*map), sc), kStep);
    AllocatorConfig ac;
    ac.agent.poll_interval = kStep;
    ac.agent.bid_timeout = kStep * 2;
    ac.agent.step = kStep;
    ac.grid = &backend_->world().grid();
    std::vector<Zone> zones = {{1, "mixer", {}, Rect{2, 1, 6, 3}},
                               {2, "packing", {}, Rect{6, 1, 10, 3}}};
    allocator_ =
        std::make_unique<AllocatorAgent>(ex_, *backend_, bus_, *make_strategy("paper"), ac, zones);
    log_path_ =
        (std::filesystem::temp_directory_path() / fmt::format("allergen-e2e-{}.jsonl", ::getpid()))
            .string();
    std::filesystem::remove(log_path_);
  }

  void TearDown() override {
    ex_.stop();
    pipeline_.reset();  // before the fleet and the backend it observes
    allocator_.reset();
    backend_.reset();
    std::filesystem::remove(log_path_);
  }

  // Builds the pipeline, then runs the executor on its own thread.
  void start() {
    nir::AllergenSensorConfig s;
    s.name = "nir-r1";
    s.robot = RobotId{1};
    s.model_path = ROBOCLEAN_SOURCE_DIR "/config/nir/allergen-model.json";
    s.emulator_library = ROBOCLEAN_SOURCE_DIR "/config/nir";
    s.emulator_seed = 11;
    s.consecutive = 3;
    s.scan_interval = milliseconds(15);
    // The link's deadlines follow the test scale: TSan slows the emulator on the pty as well.
    s.link.command_timeout = scaled(milliseconds(300));
    s.link.scan_margin = scaled(milliseconds(500));
    s.link.data_timeout = scaled(milliseconds(300));
    AllergenPipelineConfig pc;
    pc.sensors = {s};
    pc.log_path = log_path_;
    pc.priority = 0;
    pc.deadline = std::chrono::minutes(10);
    pc.log = [this](const std::string& line) {
      std::lock_guard lock(lines_mutex_);
      lines_.push_back(line);
    };
    auto p = AllergenPipeline::create(ex_, *allocator_, clock_, pc, backend_->floor_view());
    ASSERT_TRUE(p) << p.error().message;
    pipeline_ = std::move(*p);
    pipeline_->on_hit_handled([this](const HandledHit& h) {
      handled_.push_back(h);  // on the executor thread
      if (handled_.size() == want_hits_) hits_done_.set_value();
    });
    backend_->start();
    allocator_->start();
    pipeline_->start();
    ex_.start_thread();
  }

  template <class F>
  auto on_loop(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto result = task.get_future();
    ex_.post([&task] { task(); });
    EXPECT_EQ(result.wait_for(scaled(std::chrono::seconds(5))), std::future_status::ready);
    return result.get();
  }

  void dirt(const Rect& rect, const std::string& material, std::initializer_list<int> skip = {}) {
    auto& w = backend_->world();
    auto m = w.material(material);
    int i = 0;
    for (Cell c : sweep_order(w.grid(), rect)) {
      if (std::find(skip.begin(), skip.end(), i++) == skip.end()) w.add_dirt(c, 5.0, m);
    }
  }

  TaskId clean(ZoneId zone) {
    return on_loop([&] {
      TaskRequest r;
      r.zone = zone;
      r.deadline = ex_.now() + std::chrono::hours(1);
      auto t = allocator_->submit(r);
      EXPECT_TRUE(t) << t.error().message;
      return t ? t->task.id : TaskId{0};
    });
  }

  std::vector<TaskRecord> allergen_tasks() {
    auto all = on_loop([&] { return allocator_->tasks(); });
    std::erase_if(all, [](const TaskRecord& r) { return r.task.origin != TaskOrigin::Allergen; });
    return all;
  }

  bool wait_done(TaskId id, std::chrono::seconds timeout) {
    return eventually(
        [&] {
          auto r = on_loop([&] { return allocator_->task(id); });
          return r && is_final(r->task.state);
        },
        timeout);
  }

  std::vector<nlohmann::json> log_lines() {
    std::vector<nlohmann::json> out;
    std::ifstream in(log_path_);
    for (std::string line; std::getline(in, line);)
      out.push_back(nlohmann::json::parse(line));
    return out;
  }

  RealExecutor ex_;
  SystemClock clock_;
  InProcessBus bus_{ex_};
  std::unique_ptr<sim::SimulatorBackend> backend_;
  std::unique_ptr<AllocatorAgent> allocator_;
  std::unique_ptr<AllergenPipeline> pipeline_;
  std::string log_path_;
  std::mutex lines_mutex_;
  std::vector<std::string> lines_;
  std::vector<HandledHit> handled_;
  size_t want_hits_ = 1;
  std::promise<void> hits_done_;
};

TEST_F(AllergenEndToEnd, PeanutFlourInAZoneBecomesOneAllergenTask) {
  // Sweep order of zone 1: three peanut cells, two clean ones (the positive run breaks), three
  // peanut again (a second hit while the first task is still pending).
  dirt(Rect{2, 1, 6, 3}, "peanut_flour", {3, 4});
  want_hits_ = 2;
  start();
  TaskId operator_task = clean(1);
  auto hits = hits_done_.get_future();
  ASSERT_EQ(hits.wait_for(scaled(std::chrono::seconds(8))), std::future_status::ready);
  ex_.stop();  // freeze the agents: handled_ and the fleet can be read from here

  ASSERT_GE(handled_.size(), 2u);
  const HandledHit& first = handled_[0];
  EXPECT_EQ(first.hit.material, "peanut_flour");
  EXPECT_EQ(first.hit.sensor, "nir-r1");
  EXPECT_EQ(first.hit.robot, RobotId{1});
  EXPECT_EQ(first.hit.zone, ZoneId{1});
  EXPECT_GE(first.hit.scans, 3);
  // The evidence kept with the alert: the spectrum and the limits of the class it matched.
  nlohmann::json evidence = nlohmann::json::parse(first.evidence, nullptr, false);
  ASSERT_TRUE(evidence.is_object()) << first.evidence;
  EXPECT_EQ(evidence["label"], "peanut_flour");
  EXPECT_GT(evidence["absorbance"].size(), 20u);
  EXPECT_EQ(evidence["absorbance"].size(), evidence["wavelengths_nm"].size());
  if (evidence["limit"].get<double>() > 0) {
    // A version 2 model: one statistic of distance and Q against one limit.
    EXPECT_LT(evidence["statistic"].get<double>(), evidence["limit"].get<double>());
  } else {
    EXPECT_LT(evidence["distance"].get<double>(), evidence["distance_limit"].get<double>());
    EXPECT_LT(evidence["q_residual"].get<double>(), evidence["q_limit"].get<double>());
  }
  ASSERT_EQ(first.decision.outcome, AllergenOutcome::Submitted) << first.decision.error;
  EXPECT_EQ(handled_[1].decision.outcome, AllergenOutcome::AlreadyPending);
  EXPECT_EQ(handled_[1].decision.task, first.decision.task);

  auto tasks = allocator_->tasks();
  std::erase_if(tasks, [](const TaskRecord& r) { return r.task.origin != TaskOrigin::Allergen; });
  ASSERT_EQ(tasks.size(), 1u);
  EXPECT_EQ(tasks[0].task.id, *first.decision.task);
  EXPECT_NE(tasks[0].task.id, operator_task);
  EXPECT_EQ(tasks[0].task.zone, 1);
  EXPECT_EQ(tasks[0].task.priority, 0);
  EXPECT_EQ(tasks[0].task.deadline, first.hit.time + std::chrono::minutes(10));
  EXPECT_NE(tasks[0].note.find("peanut_flour"), std::string::npos) << tasks[0].note;

  auto logged = log_lines();
  ASSERT_EQ(logged.size(), handled_.size());  // every hit is an alert, pending task or not
  EXPECT_EQ(logged[0]["material"], "peanut_flour");
  EXPECT_EQ(logged[0]["sensor"], "nir-r1");
  EXPECT_EQ(logged[0]["robot"], 1);
  EXPECT_EQ(logged[0]["zone"], 1);

  auto c = pipeline_->status().at(0);
  EXPECT_EQ(c.errors, 0u);
  EXPECT_GE(c.references, 1u);
  for (const HandledHit& h : handled_) {
    auto us = [](auto d) {
      return std::chrono::duration_cast<std::chrono::microseconds>(d).count();
    };
    std::printf(
        "[ figure ] scan completing the hit -> log fsync'ed: %lld us, -> task decided on "
        "the executor: %lld us (%s)\n",
        static_cast<long long>(us(h.logged - h.scanned)),
        static_cast<long long>(us(h.queued - h.scanned)),
        h.decision.outcome == AllergenOutcome::Submitted ? "submitted" : "already pending");
  }
}

TEST_F(AllergenEndToEnd, AllergenFreePowderMakesNoTask) {
  dirt(Rect{6, 1, 10, 3}, "sugar");  // a powder the model knows, not an allergen
  start();
  TaskId t = clean(2);
  ASSERT_TRUE(wait_done(t, std::chrono::seconds(8)));
  auto c = pipeline_->status().at(0);
  EXPECT_TRUE(allergen_tasks().empty());
  ex_.stop();
  EXPECT_TRUE(handled_.empty());
  EXPECT_TRUE(log_lines().empty());
  EXPECT_GE(c.scans, 10u);  // it was looking, all along the run
  EXPECT_GE(c.labels["sugar"], 3u) << "the sensor never saw the sugar it drove over";
  EXPECT_EQ(c.positives, 0u);
  EXPECT_EQ(c.hits, 0u);
}

}  // namespace
}  // namespace roboclean::service
