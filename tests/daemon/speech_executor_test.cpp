// The speech executor on the real allocator, simulator and intake in virtual time: tasks per zone
// with priority, deadline and robot; negation and cancel; answers; robot commands through a fake
// port, team-wide ones only after "yes" from the same speaker within the timeout.
#include "daemon/api/speech_executor.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/virtual_executor.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/api/json.hpp"
#include "daemon/config/config_load.hpp"
#include "daemon/service/fleet_recorder.hpp"
#include "daemon/service/task_intake.hpp"
#include "daemon/service/voice.hpp"
#include "simulator_backend/simulator_backend.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

struct FakeRobotControl : api::RobotControlPort {
  std::vector<std::string> calls;
  bool refuse = false;
  Result<void> command(int64_t robot, std::string_view command, std::string_view actor) override {
    calls.push_back(fmt::format("{} {} {}", robot, command, actor));
    if (refuse) return fail(Errc::Rejected, "battery too low");
    return {};
  }
};

class SpeechExecutorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config::LoadOptions o;
    o.path = std::string(ROBOCLEAN_SOURCE_DIR) + "/config/roboclean.sim.toml";
    o.env.state_directory = dir_.path();
    auto c = config::load_config(o);
    ASSERT_TRUE(c) << c.error().message;
    config_ = std::move(*c);
    store_ = store::make_memory_store();
    backend_ = std::make_unique<sim::SimulatorBackend>(
        executor_, std::make_unique<sim::SimWorld>(*config_.factory_map, config_.simulator.rates),
        Duration(1000));
    AllocatorConfig ac;
    ac.grid = &config_.factory_map->grid;
    allocator_ = std::make_unique<AllocatorAgent>(
        executor_, *backend_, bus_, std::move(*make_strategy("paper")), ac, config_.zones);
    recorder_ = std::make_unique<service::FleetRecorder>(executor_, *store_, hub_, metrics_);
    allocator_->add_observer(recorder_.get());
    intake_ = std::make_unique<service::TaskIntake>(executor_, *allocator_, *store_, metrics_);
    ASSERT_TRUE(intake_->init());
    controller_ = std::make_unique<api::Controller>(executor_, *allocator_, *store_, *intake_,
                                                    metrics_, info_, 1h);
    backend_->start();
    allocator_->start();
    executor_.run_for(5s);  // robots come online
  }

  api::SpeechOutcome say(std::string_view text, std::string session = "mic") {
    api::SpeechSource s;
    s.session = std::move(session);
    s.actor = "test";
    return controller_->say(text, s);
  }
  size_t open_tasks() const {
    size_t n = 0;
    for (const auto& t : allocator_->tasks())
      n += is_final(t.task.state) ? 0 : 1;
    return n;
  }

  roboclean::testing::TempDir dir_;
  config::DaemonConfig config_;
  VirtualExecutor executor_{TimePoint(std::chrono::hours(24 * 365 * 50))};
  InProcessBus bus_{executor_};
  api::Metrics metrics_;
  api::EventHub hub_;
  api::ServiceInfo info_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<service::FleetRecorder> recorder_;
  std::unique_ptr<sim::SimulatorBackend> backend_;
  std::unique_ptr<AllocatorAgent> allocator_;
  std::unique_ptr<service::TaskIntake> intake_;
  std::unique_ptr<api::Controller> controller_;
};

TEST_F(SpeechExecutorTest, OneSpeechTaskPerZoneWithUrgencyAndDeadline) {
  auto two = say("clean the oven hall and the packing aisle");
  ASSERT_EQ(two.tasks.size(), 2u) << two.reply;
  EXPECT_EQ(two.action, "tasks_added");
  EXPECT_EQ(two.tasks[0].task.zone, 1);
  EXPECT_EQ(two.tasks[1].task.zone, 3);
  EXPECT_EQ(two.tasks[0].task.origin, TaskOrigin::Speech);
  EXPECT_EQ(two.tasks[0].task.priority, 1);
  EXPECT_EQ(two.tasks[0].task.deadline, executor_.now() + 1h);
  EXPECT_THAT(two.reply, HasSubstr("Oven hall"));
  EXPECT_THAT(two.reply, HasSubstr("Packing aisle"));

  auto urgent = say("clean next to the coffee roaster urgently within 20 minutes");
  ASSERT_EQ(urgent.tasks.size(), 1u) << urgent.reply;
  EXPECT_EQ(urgent.tasks[0].task.zone, 2);
  EXPECT_EQ(urgent.tasks[0].task.priority, 0);
  EXPECT_EQ(urgent.tasks[0].task.deadline, executor_.now() + 20min);
  EXPECT_THAT(urgent.reply, HasSubstr("urgently"));
  EXPECT_EQ(open_tasks(), 3u);
}

TEST_F(SpeechExecutorTest, NegationAndNonsenseChangeNothing) {
  for (const char* text : {"don't clean next to the coffee roaster", "sing me a song",
                           "do not clean the oven hall urgently", "clean the moon"}) {
    auto o = say(text);
    EXPECT_EQ(o.action, "none") << text;
    EXPECT_TRUE(o.tasks.empty()) << text;
    EXPECT_FALSE(o.reply.empty()) << text;
  }
  EXPECT_EQ(open_tasks(), 0u);
  EXPECT_THAT(say("clean the bakery").reply, HasSubstr("Did you mean"));
}

TEST_F(SpeechExecutorTest, CancelTheZonesTasks) {
  auto added = say("clean the packing aisle");
  ASSERT_EQ(added.tasks.size(), 1u);
  auto cancelled = say("cancel the packing task");
  EXPECT_EQ(cancelled.action, "tasks_cancelled") << cancelled.reply;
  EXPECT_EQ(cancelled.cancelled, std::vector<TaskId>{added.tasks[0].task.id});
  EXPECT_EQ(open_tasks(), 0u);
  EXPECT_THAT(say("cancel the packing task").reply, HasSubstr("no open task"));
}

TEST_F(SpeechExecutorTest, ANamedRobotGetsTheTask) {
  for (RobotId r : {3, 2}) {
    auto o = say(fmt::format("robot {} clean line 2", r));
    ASSERT_EQ(o.tasks.size(), 1u) << o.reply;
    TaskId id = o.tasks[0].task.id;
    executor_.run_for(30s);
    auto t = allocator_->task(id);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->robot, r) << "task " << id;
    EXPECT_EQ(api::to_json(*t)["requested_robot"], r);
  }
  auto anyone = say("clean line 2");
  ASSERT_EQ(anyone.tasks.size(), 1u) << anyone.reply;
  EXPECT_TRUE(api::to_json(anyone.tasks[0])["requested_robot"].is_null());
}

TEST_F(SpeechExecutorTest, RobotCommandsGoThroughThePort) {
  // Unless told otherwise, the controller sends them to the fleet.
  auto to_fleet = say("pause robot 2");
  EXPECT_EQ(to_fleet.action, "robot_command") << to_fleet.reply;

  FakeRobotControl port;
  controller_->set_robot_control(port);
  auto paused = say("pause robot 2");
  EXPECT_EQ(paused.action, "robot_command");
  EXPECT_EQ(port.calls, std::vector<std::string>{"2 pause speech test"});
  EXPECT_EQ(paused.reply, "Robot 2 paused.");
  port.refuse = true;
  EXPECT_THAT(say("send robot 1 home").reply, HasSubstr("battery too low"));
}

TEST_F(SpeechExecutorTest, TeamCommandsWaitForYesFromTheSameSpeaker) {
  FakeRobotControl port;
  controller_->set_robot_control(port);
  auto asked = say("stop cleaning", "mic-a");
  EXPECT_EQ(asked.action, "confirm_needed");
  EXPECT_THAT(asked.reply, HasSubstr("Say yes"));
  EXPECT_TRUE(port.calls.empty());
  EXPECT_EQ(say("yes", "mic-b").reply, "There is nothing to confirm.");
  auto yes = say("yes", "mic-a");
  EXPECT_EQ(yes.action, "confirmed") << yes.reply;
  EXPECT_EQ(port.calls.size(), 3u);
  EXPECT_EQ(yes.reply, "All 3 robots stopped.");
  EXPECT_EQ(say("yes", "mic-a").reply, "There is nothing to confirm.");  // once only

  port.calls.clear();
  say("send everyone home", "mic-a");
  EXPECT_EQ(say("no", "mic-a").action, "dropped");
  EXPECT_EQ(say("yes", "mic-a").action, "none");
  say("pause all robots", "mic-a");
  executor_.run_for(31s);
  EXPECT_EQ(say("yes", "mic-a").action, "none");  // the confirmation timed out
  say("pause all robots", "mic-a");
  say("what is left to clean", "mic-a");  // anything else said drops it
  EXPECT_EQ(say("yes", "mic-a").action, "none");
  EXPECT_TRUE(port.calls.empty());
}

TEST_F(SpeechExecutorTest, QueriesAreAnsweredFromTheFleet) {
  EXPECT_EQ(say("what is left to clean").reply, "Nothing is left to clean.");
  EXPECT_EQ(say("any allergen alerts").reply, "There are no open allergen alerts.");
  EXPECT_THAT(say("where is robot 1").reply, HasSubstr("Robot 1 is on its base"));
  EXPECT_THAT(say("robot 2 battery").reply, HasSubstr("percent"));
  EXPECT_THAT(say("team status").reply, HasSubstr("3 robots, 3 online"));
  say("clean the oven hall");
  executor_.run_for(60s);
  EXPECT_THAT(say("what is left to clean").reply, HasSubstr("1 task is left: Oven hall"));
  auto doing = say("what are the robots doing");
  EXPECT_THAT(doing.reply, HasSubstr("is cleaning Oven hall"));
  store::AllergenAlert a;
  a.at = executor_.now();
  a.sensor = "nir-1";
  a.allergen = "peanut_flour";
  a.zone = 8;
  ASSERT_TRUE(store_->add_alert(a));
  EXPECT_THAT(say("any allergen alerts").reply,
              HasSubstr("1 open allergen alert: peanut flour in Sieve corner"));
}

// "robot clean" is how the recogniser hears the default wake phrase; another configured phrase
// must not wake on it.
TEST(VoiceSettingsTest, TheHeardAsFormsGoWithTheDefaultWakePhraseOnly) {
  config::SpeechSettings s;
  speech::VoiceSettings standard = service::voice_settings(s);
  EXPECT_EQ(standard.recognizer.wake, "robo clean");
  EXPECT_EQ(standard.recognizer.wake_heard_as, std::vector<std::string>{"robot clean"});
  s.wake_phrase = "hey mop";
  speech::VoiceSettings custom = service::voice_settings(s);
  EXPECT_EQ(custom.recognizer.wake, "hey mop");
  EXPECT_TRUE(custom.recognizer.wake_heard_as.empty());
}

}  // namespace
