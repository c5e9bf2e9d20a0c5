// RobotBackend over Botvacs on their serial consoles (backend.kind = "neato_serial"): our own
// zone cleaning on the factory map (driver, localizer, zone_run), docking through the firmware's
// SEND_TO_BASE event, and the firmware's own cleans and alerts read back as robot state.
//
// Each robot has a job thread that drives it (a zone run, a trip home) and a strand on a small
// pool for the short calls (status, find me); both share its console, one command at a time.
// The job moves on only while its agent keeps polling: after `watchdog` without a status read
// the wheels are disabled and the run holds until the agent is back (docs/neato-serial.md).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agents/estimates.hpp"
#include "agents/factory_map.hpp"
#include "agents/floor_view.hpp"
#include "agents/in_flight.hpp"
#include "agents/robot_backend.hpp"
#include "base/clock.hpp"
#include "base/executor.hpp"
#include "neato_client/work_pool.hpp"
#include "neato_serial/console.hpp"
#include "neato_serial/driver.hpp"

namespace roboclean::neato_serial {

struct SerialRobotConfig {
  std::string device;         // a tty path or usb:VID[:PID] (console_device.hpp)
  std::optional<Cell> start;  // its base cell; default: robot i is the i-th base on the map
};

struct SerialBackendConfig {
  std::vector<SerialRobotConfig> robots;
  std::shared_ptr<const FactoryMap> factory_map;  // required
  Duration watchdog{10'000};   // no status read for this long: the wheels are disabled
  Duration dock_wait{90'000};  // for SEND_TO_BASE to end on the charge contacts
  ConsoleTiming console;
  DriveSettings drive;
  LocalizerConfig localizer;
};

class SerialBackend final : public RobotBackend, public FloorView {
 public:
  SerialBackend(Executor& executor, SerialBackendConfig config, const Clock& clock);
  ~SerialBackend() override;
  SerialBackend(const SerialBackend&) = delete;
  SerialBackend& operator=(const SerialBackend&) = delete;

  void start() override;
  void stop(Duration grace, StoppedCallback stopped) override;
  void discover(DiscoverCallback done) override;
  void query_status(RobotId robot, StatusCallback done) override;
  void clean_zone(RobotId robot, const Zone& zone, CommandCallback done) override;
  void resume_zone(RobotId robot, const Zone& zone, int32_t swept, CommandCallback done) override;
  void stop_cleaning(RobotId robot, CommandCallback done) override;
  void pause(RobotId robot, CommandCallback done) override;
  void resume(RobotId robot, CommandCallback done) override;
  void send_to_base(RobotId robot, CommandCallback done) override;
  // PlaySound SoundID 20, the D series' "find me".
  void find_me(RobotId robot, CommandCallback done) override;
  // The robot clears its own bin alert when the bin goes back in: this checks that it has.
  void bin_emptied(RobotId robot, CommandCallback done) override;
  Result<Estimate> estimate(RobotId robot, const Zone& zone) override;
  std::optional<int64_t> travel_from_here(RobotId robot, const Zone& zone) override;
  FloorView* floor_view() override { return this; }

  // FloorView: where the localiser has each robot.
  void on_cell_cleaned(CellListener) override {}
  std::vector<RobotSpot> robot_spots() const override;
  Layers layers(Duration recent) const override;
  std::vector<Cell> route_ahead(RobotId, size_t) const override { return {}; }

 private:
  struct Robot;
  struct Job;
  Robot* find(RobotId id);
  template <class T>
  void run(RobotId robot, std::function<void(T)> done, std::function<T(Robot&)> work);
  void post_result(CommandCallback done, Result<void> result);
  void request(RobotId robot, Job job);
  void job_thread(Robot& r);
  void run_job(Robot& r, Job& job, uint64_t generation);
  void run_clean(Robot& r, Job& job, const Driver::Check& check);
  void go_home(Robot& r, const Driver::Check& check);
  Result<void> dock(Robot& r, const Driver::Check& check);
  std::string where_it_should_be(const Robot& r, Pose2 known) const;
  Result<RobotStatus> read_status(Robot& r);
  Result<void> firmware_command(Robot& r, const std::vector<std::string>& commands);

  Executor& executor_;
  SerialBackendConfig config_;
  const Clock& clock_;
  Estimator estimator_;
  std::vector<std::unique_ptr<Robot>> robots_;
  InFlight in_flight_;
  bool stopped_ = false;
  std::shared_ptr<std::atomic<bool>> alive_ = std::make_shared<std::atomic<bool>>(true);
  neato::WorkPool pool_;  // last: its threads stop before the robots go away
};

}  // namespace roboclean::neato_serial
