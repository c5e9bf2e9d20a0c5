// A scripted Botvac console on a pty, for the console's tests: each line it reads is a
// command, answered (echo, CRLF rows, 0x1A) by the test's handler after an optional delay. It
// notes when each command came and when its answer was written.
#pragma once

#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "serial_link/pty.hpp"

namespace roboclean::testing {

struct RobotAnswer {
  std::string text;  // the whole frame as the robot writes it
  std::chrono::milliseconds delay{0};
};

class PtyRobot {
 public:
  using Steady = std::chrono::steady_clock;
  struct Exchange {
    std::string command;
    // When the command was read, and when its answer began to be written (the console cannot
    // have had it sooner).
    Steady::time_point came, answered;
  };
  using Handler = std::function<std::optional<RobotAnswer>(const std::string& command)>;

  explicit PtyRobot(Handler handler) : handler_(std::move(handler)) {
    auto pty = open_pty_pair();
    if (!pty) return;
    pty_ = *pty;
    thread_ = std::thread([this] { serve(); });
  }
  ~PtyRobot() { unplug(); }
  PtyRobot(const PtyRobot&) = delete;
  PtyRobot& operator=(const PtyRobot&) = delete;

  // The tty's path ("/dev/pts/N"); empty when the pty could not be made.
  const std::string& path() const { return pty_.path; }

  // As a pulled cable: the pty is gone, and a console reading it sees the device lost.
  void unplug() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    close_pty_pair(pty_);
  }

  std::vector<Exchange> exchanges() const {
    std::lock_guard lock(mutex_);
    return exchanges_;
  }

  // The frame of a reply: the echo, the rows, CRLF line ends and the end mark.
  static std::string frame(const std::string& echo, const std::vector<std::string>& rows) {
    std::string out = echo + "\r\n";
    for (const std::string& r : rows)
      out += r + "\r\n";
    return out + '\x1a';
  }

 private:
  void serve() {
    std::string pending;
    while (!stop_) {
      pollfd p{pty_.master, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      char buf[512];
      ssize_t n = ::read(pty_.master, buf, sizeof buf);
      if (n <= 0) continue;
      pending.append(buf, size_t(n));
      for (size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
        std::string command = pending.substr(0, nl);
        pending.erase(0, nl + 1);
        answer(command);
      }
    }
  }

  // Noted before the answer goes, so that a test that has the answer sees the exchange.
  void answer(const std::string& command) {
    Exchange e{command, Steady::now(), {}};
    auto a = handler_(command);
    if (a) std::this_thread::sleep_for(a->delay);
    e.answered = Steady::now();
    {
      std::lock_guard lock(mutex_);
      exchanges_.push_back(e);
    }
    if (a) (void)!::write(pty_.master, a->text.data(), a->text.size());
  }

  Handler handler_;
  PtyPair pty_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<Exchange> exchanges_;
};

}  // namespace roboclean::testing
