// The port through which agents query and command robots (docs/architecture.md).
#pragma once

#include <functional>
#include <vector>

#include "agents/estimates.hpp"
#include "agents/floor_view.hpp"
#include "agents/robot_status.hpp"
#include "agents/zone.hpp"
#include "base/result.hpp"
#include "base/time.hpp"

namespace roboclean {

/// A fleet of robots behind one API: the simulator or the Neato cloud.
///
/// Calls return at once; each completion callback runs later on the agents' executor, never on
/// a backend thread and never inside the call that started it.
class RobotBackend {
 public:
  using DiscoverCallback = std::function<void(Result<std::vector<RobotInfo>>)>;
  using StatusCallback = std::function<void(Result<RobotStatus>)>;
  using CommandCallback = std::function<void(Result<void>)>;
  using StoppedCallback = std::function<void()>;
  using ChangedCallback = std::function<void(RobotId)>;

  virtual ~RobotBackend() = default;

  /// Begins work: the simulator starts stepping its world. Once, on the executor.
  virtual void start() = 0;
  /// Takes no new work and runs @p stopped on the executor once every call in flight has been
  /// answered, or after @p grace at the latest (answers after that are dropped).
  virtual void stop(Duration grace, StoppedCallback stopped) = 0;

  /// For robots that push their state: @p changed runs on the executor when a robot reported a
  /// new state, so that its agent polls now instead of at its next interval. Called on the
  /// executor; a later call replaces the callback. The default: robots are only polled.
  virtual void on_status_changed(ChangedCallback /*changed*/) {}

  /// Lists the robots the backend can reach (online or not).
  virtual void discover(DiscoverCallback done) = 0;
  /// Reads a robot's state; an unreachable robot fails with Errc::Offline.
  virtual void query_status(RobotId robot, StatusCallback done) = 0;
  /// Starts cleaning @p zone: travel from the base, reverse-S sweep, return to base.
  virtual void clean_zone(RobotId robot, const Zone& zone, CommandCallback done) = 0;
  /// Goes on with a zone whose run was stopped for urgent work, @p swept cells of its sweep
  /// done (RobotStatus::swept). A robot that cannot resume another run cleans the zone again:
  /// the default.
  virtual void resume_zone(RobotId robot, const Zone& zone, int32_t /*swept*/,
                           CommandCallback done) {
    clean_zone(robot, zone, std::move(done));
  }
  virtual void stop_cleaning(RobotId robot, CommandCallback done) = 0;
  virtual void pause(RobotId robot, CommandCallback done) = 0;
  virtual void resume(RobotId robot, CommandCallback done) = 0;
  virtual void send_to_base(RobotId robot, CommandCallback done) = 0;
  /// Makes the robot beep so that people can find it (Neato findMe).
  virtual void find_me(RobotId robot, CommandCallback done) = 0;
  /// Someone emptied the robot's dust bin: clears the bin-full alert (Neato dismissCurrentAlert).
  virtual void bin_emptied(RobotId robot, CommandCallback done) = 0;

  /// The paper's MoveTime and CleanTime for @p robot and @p zone, in steps. Synchronous: it is
  /// computed from the factory map, not asked of the robot.
  /// @returns an Errc::Invalid error when the zone cannot be reached.
  virtual Result<Estimate> estimate(RobotId robot, const Zone& zone) = 0;
  /// Steps from where the robot is now straight to the zone's first free cell; nullopt when
  /// its position is unknown (a real robot's estimates start at its base).
  virtual std::optional<int64_t> travel_from_here(RobotId /*robot*/, const Zone& /*zone*/) {
    return std::nullopt;
  }

  /// Containment of a spill: no route may cross @p cells (a way around where one exists) until
  /// lift_quarantine(@p key). A robot that plans its own routes ignores it: the default.
  virtual void quarantine(TaskId /*key*/, const std::vector<Cell>& /*cells*/) {}
  virtual void lift_quarantine(TaskId /*key*/) {}

  /// The simulated floor, for emulated sensors; null for real robots.
  virtual FloorView* floor_view() { return nullptr; }
};

}  // namespace roboclean
