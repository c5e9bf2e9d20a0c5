// The Botvac's console: one command at a time over a byte stream, with the echo checked, the
// gap the firmware needs between commands, and a timeout.
#pragma once

#include <mutex>
#include <string>
#include <string_view>

#include "base/clock.hpp"
#include "base/result.hpp"
#include "neato_serial/console_reply.hpp"
#include "serial_link/byte_stream.hpp"

namespace roboclean::neato_serial {

struct ConsoleTiming {
  Duration gap{50};                   // between a reply and the next command
  Duration gap_after_test_mode{150};  // after TestMode On, while the motor bus powers up
  Duration timeout{3000};             // for one reply
  size_t max_reply = 64 * 1024;       // a scan is 5-14 KB
};

/// Runs console commands on one robot. Safe to call from several threads: commands queue.
///
/// Errors: Errc::Invalid for a command that is not one printable line (nothing is sent);
/// Errc::Timeout when no complete reply came in time (the command may have run: never repeat a
/// motion blindly); Errc::Transport when the device went away (the next call reopens it);
/// Errc::Rejected for "Unknown Cmd"; Errc::Protocol for a reply that is not the command's.
class Console {
 public:
  Console(Transport& link, const Clock& clock, ConsoleTiming timing = {});

  Result<ConsoleReply> run(std::string_view command);
  std::string describe() const { return link_.describe(); }

 private:
  Result<void> ready();
  void wait_gap() const;
  Result<std::string> read_frame(SteadyTime deadline, std::string_view command);

  Transport& link_;
  const Clock& clock_;
  ConsoleTiming timing_;
  std::mutex mutex_;
  SteadyTime last_reply_{};
  Duration next_gap_{0};
};

}  // namespace roboclean::neato_serial
