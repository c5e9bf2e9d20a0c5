// RobotBackend over Valetudo robots on the plant LAN: one ValetudoClient per robot, HTTP on a
// small worker pool (one strand per robot, so a robot that stopped answering holds only its own
// requests), completions back through Executor::post. Also a FloorView that places the robots
// where their maps say they are (docs/valetudo.md).
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

#include "agents/estimates.hpp"
#include "agents/floor_view.hpp"
#include "agents/in_flight.hpp"
#include "agents/robot_backend.hpp"
#include "base/executor.hpp"
#include "neato_client/curl_transport.hpp"
#include "neato_client/retry.hpp"
#include "neato_client/work_pool.hpp"
#include "valetudo_client/attribute_follower.hpp"
#include "valetudo_client/valetudo_client.hpp"

namespace roboclean::valetudo {

class ValetudoBackend final : public RobotBackend, public FloorView {
 public:
  // Production: libcurl (plain HTTP allowed), the real sleep.
  ValetudoBackend(Executor& executor, ValetudoBackendConfig config);
  // Tests: any transport and event source (both must outlive the backend), clock and sleep.
  ValetudoBackend(Executor& executor, ValetudoBackendConfig config, neato::HttpTransport& transport,
                  EventSource& events, neato::Environment env);
  ~ValetudoBackend() override;
  ValetudoBackend(const ValetudoBackend&) = delete;
  ValetudoBackend& operator=(const ValetudoBackend&) = delete;

  // Opens each robot's state stream (follow_state).
  void start() override;
  void stop(Duration grace, StoppedCallback stopped) override;
  void on_status_changed(ChangedCallback changed) override { changed_ = std::move(changed); }
  void discover(DiscoverCallback done) override;
  void query_status(RobotId robot, StatusCallback done) override;
  void clean_zone(RobotId robot, const Zone& zone, CommandCallback done) override;
  void stop_cleaning(RobotId robot, CommandCallback done) override;
  void pause(RobotId robot, CommandCallback done) override;
  // BasicControl "start" goes on with a paused job.
  void resume(RobotId robot, CommandCallback done) override;
  void send_to_base(RobotId robot, CommandCallback done) override;
  void find_me(RobotId robot, CommandCallback done) override;
  // Dismisses the robot's dust-bin-full events (/api/v2/events/ID/interact "ok").
  void bin_emptied(RobotId robot, CommandCallback done) override;
  Result<Estimate> estimate(RobotId robot, const Zone& zone) override;
  FloorView* floor_view() override { return this; }

  // FloorView: positions only (a real robot reports no cleaned cells or dirt).
  void on_cell_cleaned(CellListener) override {}
  std::vector<RobotSpot> robot_spots() const override;
  Layers layers(Duration recent) const override;
  std::vector<Cell> route_ahead(RobotId, size_t) const override { return {}; }

  size_t queued() const { return pool_.queued(); }
  // For tests: the state stream of @p robot (zeros when it is not followed).
  FollowerCounts stream_counts(RobotId robot);

 private:
  struct Robot;
  Robot* find(RobotId id);
  template <class T>
  void run(RobotId robot, std::function<void(T)> done, std::function<T(Robot&)> work);
  void command(RobotId robot, Command c, CommandCallback done);
  Result<RobotStatus> read_status(Robot& r);
  void read_pose(Robot& r, const RobotStatus& status);
  Result<void> start_zone(Robot& r, const Zone& zone);
  void make_robots(neato::HttpTransport& transport);
  void pushed(Robot& r, const Attributes& a);  // on the robot's follower thread
  void stop_following();

  Executor& executor_;
  ValetudoBackendConfig config_;
  neato::Environment env_;
  std::unique_ptr<neato::CurlTransport> owned_transport_;
  std::unique_ptr<CurlEventSource> owned_events_;
  EventSource* events_ = nullptr;
  ChangedCallback changed_;  // executor only
  std::vector<std::unique_ptr<Robot>> robots_;
  std::unique_ptr<Estimator> estimator_;
  InFlight in_flight_;
  bool stopped_ = false;
  std::shared_ptr<std::atomic<bool>> alive_ = std::make_shared<std::atomic<bool>>(true);
  neato::WorkPool pool_;  // last: its threads stop before the robots go away
};

}  // namespace roboclean::valetudo
