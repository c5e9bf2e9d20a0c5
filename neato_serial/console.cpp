#include "neato_serial/console.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <optional>
#include <thread>

namespace roboclean::neato_serial {
namespace {

// A command is one line of printable ASCII; a leading space makes the firmware refuse it.
Result<void> check_command(std::string_view command) {
  if (command.empty() || command.size() > 200) {
    return fail(Errc::Invalid, "console command: empty or longer than 200 characters");
  }
  if (command.front() == ' ') return fail(Errc::Invalid, "console command: starts with a space");
  for (char c : command) {
    auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      return fail(Errc::Invalid, fmt::format("console command: byte 0x{:02x} is not text", u));
    }
  }
  return {};
}

bool starts_test_mode(std::string_view command) {
  std::string lower(command);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return lower.rfind("testmode on", 0) == 0;
}

// The reply in @p frame (up to its end mark) when it is @p command's: from the echo line on.
// Noise before the echo on its line (a boot banner, line noise on a UART) is dropped.
std::optional<std::string> own_reply(const std::string& frame, std::string_view command) {
  size_t first = frame.find_first_not_of("\r\n ");
  size_t eol = frame.find_first_of("\r\n", first);
  if (first == std::string::npos || eol == std::string::npos) return std::nullopt;
  std::string_view line = std::string_view(frame).substr(first, eol - first);
  if (line.rfind("Unknown Cmd", 0) == 0 || echoes(line, command)) return frame.substr(first);
  std::string_view verb = command.substr(0, command.find(' '));
  for (std::string_view tail : {command, verb}) {
    if (line.size() > tail.size() && echoes(line.substr(line.size() - tail.size()), tail)) {
      return frame.substr(first + line.size() - tail.size());
    }
  }
  return std::nullopt;
}

}  // namespace

Console::Console(Transport& link, const Clock& clock, ConsoleTiming timing)
    : link_(link), clock_(clock), timing_(timing) {}

// Opens the device when it is closed (it may have come back), and drops bytes already waiting:
// the rest of a reply that came after its command had timed out.
Result<void> Console::ready() {
  if (!link_.is_open()) {
    if (auto ok = link_.open(); !ok) return ok;
    next_gap_ = Duration(0);
  }
  std::array<uint8_t, 512> junk{};
  for (size_t dropped = 0;;) {
    auto n = link_.read(junk, clock_.steady_now());
    if (!n) return n.error().code == Errc::Timeout ? Result<void>{} : std::unexpected(n.error());
    dropped += *n;
    if (dropped > timing_.max_reply) {
      link_.close();  // a line that never stops talking: start a fresh session next time
      return fail(Errc::Protocol, link_.describe() + ": the device sends without being asked");
    }
  }
}

void Console::wait_gap() const {
  if (next_gap_ == Duration(0)) return;
  // One more millisecond: the clock counts whole ones, so a difference of 50 may be 49.1 ms.
  Duration left = next_gap_ + Duration(1) - (clock_.steady_now() - last_reply_);
  if (left > Duration(0)) std::this_thread::sleep_for(left);
}

// Reads up to the end mark of the reply that echoes @p command; an earlier reply (of a
// command that timed out) is skipped.
Result<std::string> Console::read_frame(SteadyTime deadline, std::string_view command) {
  std::string frame;
  std::array<uint8_t, 4096> buffer{};
  for (;;) {
    auto n = link_.read(buffer, deadline);
    if (!n) {
      if (n.error().code != Errc::Timeout) return std::unexpected(n.error());
      return fail(Errc::Timeout, fmt::format("{}: {}: no complete reply in {} ms", link_.describe(),
                                             command, timing_.timeout.count()));
    }
    for (size_t i = 0; i < *n; ++i) {
      frame.push_back(char(buffer[i]));
      if (buffer[i] != uint8_t(kReplyEnd)) continue;
      if (auto ours = own_reply(frame, command)) return *ours;
      frame.clear();  // a stale reply: keep reading for ours
    }
    if (frame.size() > timing_.max_reply) {
      link_.close();  // resynchronise on a fresh session rather than parse a runaway stream
      return fail(Errc::Protocol, fmt::format("{}: {}: reply longer than {} bytes",
                                              link_.describe(), command, timing_.max_reply));
    }
  }
}

Result<ConsoleReply> Console::run(std::string_view command) {
  if (auto ok = check_command(command); !ok) return std::unexpected(ok.error());
  std::lock_guard lock(mutex_);
  if (auto ok = ready(); !ok) return std::unexpected(ok.error());
  wait_gap();
  std::string line = std::string(command) + "\n";
  auto wrote = link_.write({reinterpret_cast<const uint8_t*>(line.data()), line.size()});
  if (!wrote) return std::unexpected(wrote.error());
  auto frame = read_frame(clock_.steady_now() + timing_.timeout, command);
  last_reply_ = clock_.steady_now();
  next_gap_ = starts_test_mode(command) ? timing_.gap_after_test_mode : timing_.gap;
  if (!frame) return std::unexpected(frame.error());
  return split_reply(*frame, command);
}

}  // namespace roboclean::neato_serial
