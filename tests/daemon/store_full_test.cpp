// A full disk (SQLite's max_page_count, SQLITE_FULL) under the control API: adding tasks,
// cancelling them, adding and removing zones turn into 503s, and after every request, answered
// or refused, the fleet in memory and the store agree.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/virtual_executor.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/config/config_load.hpp"
#include "daemon/service/fleet_recorder.hpp"
#include "daemon/service/task_intake.hpp"
#include "simulator_backend/simulator_backend.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::service;

class StoreFullTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config::LoadOptions o;
    o.path = std::string(ROBOCLEAN_SOURCE_DIR) + "/config/roboclean.sim.toml";
    o.env.state_directory = dir_.path();
    auto c = config::load_config(o);
    ASSERT_TRUE(c) << c.error().message;
    config_ = std::move(*c);
    {
      auto created = store::open_sqlite_store(dir_ / "state.db");  // the schema, uncapped
      ASSERT_TRUE(created) << created.error().message;
    }
    auto s = store::open_sqlite_store(dir_ / "state.db", store::StoreOptions{.max_page_count = 24});
    ASSERT_TRUE(s) << s.error().message;
    store_ = std::move(*s);
    backend_ = std::make_unique<sim::SimulatorBackend>(
        executor_, std::make_unique<sim::SimWorld>(*config_.factory_map, config_.simulator.rates),
        Duration(1000));
    AllocatorConfig ac;
    ac.grid = &config_.factory_map->grid;
    allocator_ = std::make_unique<AllocatorAgent>(
        executor_, *backend_, bus_, std::move(*make_strategy("paper")), ac, config_.zones);
    recorder_ = std::make_unique<FleetRecorder>(executor_, *store_, hub_, metrics_);
    allocator_->add_observer(recorder_.get());
    intake_ = std::make_unique<TaskIntake>(executor_, *allocator_, *store_, metrics_);
    ASSERT_TRUE(intake_->init());
    controller_ = std::make_unique<api::Controller>(executor_, *allocator_, *store_, *intake_,
                                                    metrics_, info_, Duration(3'600'000));
  }
  void TearDown() override { allocator_->remove_observer(recorder_.get()); }

  // Every task the fleet has is stored in the same state, and the other way round; the zones of
  // the fleet are the config's with the stored changes applied.
  void expect_agreement(const std::string& after) {
    SCOPED_TRACE(after);
    store::TaskFilter all;
    all.limit = 1'000'000;
    auto stored = store_->tasks(all);
    ASSERT_TRUE(stored) << stored.error().message;
    auto memory = allocator_->tasks();
    ASSERT_EQ(memory.size(), stored->size());
    for (const auto& t : *stored) {
      auto m = allocator_->task(t.task.id);
      ASSERT_TRUE(m) << "task " << t.task.id << " is stored but not in the fleet";
      EXPECT_EQ(to_string(m->task.state), to_string(t.task.state)) << "task " << t.task.id;
    }
    auto changes = store_->zone_changes();
    ASSERT_TRUE(changes) << changes.error().message;
    std::map<ZoneId, std::string> expected;
    for (const auto& z : config_.zones)
      expected[z.id] = z.name;
    for (ZoneId id : changes->removed)
      expected.erase(id);
    for (const auto& z : changes->added)
      expected[z.id] = z.name;
    std::map<ZoneId, std::string> fleet;
    for (const auto& z : allocator_->zones())
      fleet[z.id] = z.name;
    EXPECT_EQ(fleet, expected);
  }

  api::ApiReply post_task() {
    return controller_->add_task(api::ApiRequest{{}, {}, R"({"zone": 2})", "127.0.0.1"});
  }

  roboclean::testing::TempDir dir_;
  config::DaemonConfig config_;
  // Never run: no auctions, so only the API's requests change anything.
  VirtualExecutor executor_{TimePoint(std::chrono::hours(24 * 365 * 50))};
  InProcessBus bus_{executor_};
  api::Metrics metrics_;
  api::EventHub hub_;
  api::ServiceInfo info_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<sim::SimulatorBackend> backend_;
  std::unique_ptr<AllocatorAgent> allocator_;
  std::unique_ptr<FleetRecorder> recorder_;
  std::unique_ptr<TaskIntake> intake_;
  std::unique_ptr<api::Controller> controller_;
};

TEST_F(StoreFullTest, ChangesAreRefusedWith503AndMemoryAndStoreAgree) {
  // Tasks until the disk is full.
  int added = 0;
  api::ApiReply reply;
  for (int i = 0; i < 5000; ++i) {
    reply = post_task();
    if (reply.status != 201) break;
    ++added;
  }
  ASSERT_EQ(reply.status, 503) << reply.body;
  EXPECT_THAT(reply.body, ::testing::HasSubstr("full"));
  EXPECT_GT(added, 5);
  expect_agreement("a refused task");
  reply = post_task();
  EXPECT_EQ(reply.status, 503) << reply.body;
  expect_agreement("a second refused task");

  // Cancelling: each one adds history, so some are refused; answered or not, both agree.
  int cancel_refused = 0;
  for (const auto& t : allocator_->tasks()) {
    api::ApiRequest r{{{"id", std::to_string(t.task.id)}}, {}, "", "127.0.0.1"};
    auto c = controller_->cancel_task(r);
    ASSERT_TRUE(c.status == 200 || c.status == 503) << c.status << " " << c.body;
    cancel_refused += c.status == 503 ? 1 : 0;
    expect_agreement("cancelling task " + std::to_string(t.task.id));
  }
  EXPECT_GT(cancel_refused, 0);

  // Zones: added until refused; a removal is refused or done in both.
  int zone_refused = 0;
  for (ZoneId id = 100; id < 400 && zone_refused == 0; ++id) {
    nlohmann::json z{
        {"id", id}, {"name", std::string(200, 'z') + std::to_string(id)}, {"rect", {4, 0, 6, 2}}};
    auto a = controller_->add_zone(api::ApiRequest{{}, {}, z.dump(), "127.0.0.1"});
    ASSERT_TRUE(a.status == 201 || a.status == 503) << a.status << " " << a.body;
    zone_refused += a.status == 503 ? 1 : 0;
    expect_agreement("adding zone " + std::to_string(id));
  }
  EXPECT_GT(zone_refused, 0);
  auto d = controller_->delete_zone(api::ApiRequest{{{"id", "100"}}, {}, "", "127.0.0.1"});
  EXPECT_TRUE(d.status == 200 || d.status == 503) << d.status << " " << d.body;
  expect_agreement("removing zone 100");
}

}  // namespace
