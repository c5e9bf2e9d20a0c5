// What an operator can tell one robot agent: the commands of FleetControl::command_robot, and
// the bookkeeping of the last error the operator sees.
#include <fmt/format.h>

#include <array>

#include "agents/robot_agent.hpp"

namespace roboclean {
namespace {

constexpr std::array<const char*, 8> kCommandNames = {"pause",
                                                      "resume",
                                                      "stop",
                                                      "send_to_base",
                                                      "find_me",
                                                      "out_of_service",
                                                      "return_to_service",
                                                      "bin_emptied"};

}  // namespace

const char* to_string(RobotCommand command) {
  return kCommandNames[size_t(command)];
}

std::optional<RobotCommand> robot_command_from(std::string_view name) {
  for (size_t i = 0; i < kCommandNames.size(); ++i) {
    if (name == kCommandNames[i]) return RobotCommand(i);
  }
  return std::nullopt;
}

void RobotAgent::set_error(ErrorSource source, std::string message) {
  last_error_ = std::move(message);
  error_source_ = source;
  error_at_ = executor_.now();
}

// A poll that works clears a poll's error; a command that works clears any.
void RobotAgent::clear_error(ErrorSource source) {
  if (error_source_ == ErrorSource::None) return;
  if (source == ErrorSource::Poll && error_source_ != ErrorSource::Poll) return;
  last_error_.clear();
  error_source_ = ErrorSource::None;
  host_.robot_changed(info_.id);
}

// Ends the run where the robot stands. A robot that is not cleaning has nothing to stop (the
// robot refuses: that is success here); one out of reach is stopped when it is back.
void RobotAgent::stop_where_it_is(std::function<void(Result<void>)> done) {
  backend_.stop_cleaning(info_.id, [this, done = std::move(done), alive = alive_](Result<void> r) {
    if (*alive && !r && r.error().code != Errc::Rejected) stop_owed_ = true;
    if (!r && r.error().code == Errc::Rejected) r = {};
    done(std::move(r));
  });
}

void RobotAgent::command(RobotCommand command, const std::string& actor,
                         std::function<void(Result<void>)> done) {
  auto then = [this, done = std::move(done), alive = alive_](Result<void> r) {
    if (*alive) host_.robot_changed(info_.id);
    done(std::move(r));
  };
  const RobotId id = info_.id;
  switch (command) {
    case RobotCommand::Pause:
      return backend_.pause(id, std::move(then));
    case RobotCommand::Resume:
      return backend_.resume(id, std::move(then));
    case RobotCommand::FindMe:
      return backend_.find_me(id, std::move(then));
    case RobotCommand::BinEmptied:
      return backend_.bin_emptied(id, [this, then, alive = alive_](Result<void> r) {
        // The next poll says so too; clearing it now lets the robot bid at once.
        bool emptied = *alive && r.has_value();
        if (emptied && status_ && status_->alert == kAlertBinFull) status_->alert.clear();
        if (emptied && status_ && status_->error == kErrorBinFull) status_->error.clear();
        then(std::move(r));
        if (emptied && available()) {
          tell_allocator(Performative::RobotOnline);
        }
      });
    case RobotCommand::Stop:
      held_ = true;
      hand_back_all(fmt::format("robot {} stopped by {}", id, actor));
      return stop_where_it_is(std::move(then));
    case RobotCommand::SendToBase:
      held_ = true;  // until it is docked: otherwise it would win its own task straight back
      hand_back_all(fmt::format("robot {} sent to base by {}", id, actor));
      return stop_where_it_is([this, then, alive = alive_](Result<void> r) {
        if (!*alive || !r) return then(std::move(r));
        backend_.send_to_base(info_.id, then);
      });
    case RobotCommand::OutOfService: {
      out_of_service_ = true;
      held_ = false;
      bool out = status_ && !status_->docked;
      bool in_run =
          running_ || maybe_started_ || command_in_flight_ || (status_ && is_in_a_run(*status_));
      hand_back_all(fmt::format("robot {} taken out of service by {}", id, actor));
      if (in_run) {
        stop_robot();  // stops it and sends it home
      } else if (out) {
        backend_.send_to_base(id, [](Result<void>) {});
      }
      host_.robot_changed(id);
      executor_.post([then] { then({}); });
      return;
    }
    case RobotCommand::ReturnToService:
      out_of_service_ = false;
      held_ = false;
      if (available()) {
        // Tasks nobody could take may be announced again.
        tell_allocator(Performative::RobotOnline);
      }
      host_.robot_changed(id);
      executor_.post([then] { then({}); });
      return;
  }
}

}  // namespace roboclean
