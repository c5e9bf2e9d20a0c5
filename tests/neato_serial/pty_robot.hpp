// A scripted Botvac console on a pty, for the console's tests: each line it reads is a
// command, answered (echo, CRLF rows, 0x1A) by the test's handler after an optional delay. It
// notes when each command came and when its answer was written.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "serial_link/fd_transport.hpp"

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
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    char name[128] = {};
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0 ||
        ::ptsname_r(master_, name, sizeof name) != 0) {
      return;
    }
    path_ = name;
    // Our own slave end keeps the pty up while the console is closed, and raw from the start.
    slave_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave_ < 0 || !make_raw_tty(slave_, path_)) return;
    thread_ = std::thread([this] { serve(); });
  }
  ~PtyRobot() { unplug(); }
  PtyRobot(const PtyRobot&) = delete;
  PtyRobot& operator=(const PtyRobot&) = delete;

  // The tty's path ("/dev/pts/N"); empty when the pty could not be made.
  const std::string& path() const { return path_; }

  // As a pulled cable: the pty is gone, and a console reading it sees the device lost.
  void unplug() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (slave_ >= 0) ::close(slave_);
    if (master_ >= 0) ::close(master_);
    slave_ = master_ = -1;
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
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      char buf[512];
      ssize_t n = ::read(master_, buf, sizeof buf);
      if (n <= 0) continue;
      pending.append(buf, size_t(n));
      for (size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
        std::string command = pending.substr(0, nl);
        pending.erase(0, nl + 1);
        answer(command);
      }
    }
  }

  void answer(const std::string& command) {
    Exchange e{command, Steady::now(), {}};
    auto a = handler_(command);
    if (a) {
      std::this_thread::sleep_for(a->delay);
      e.answered = Steady::now();
      (void)!::write(master_, a->text.data(), a->text.size());
    } else {
      e.answered = Steady::now();
    }
    std::lock_guard lock(mutex_);
    exchanges_.push_back(e);
  }

  Handler handler_;
  int master_ = -1, slave_ = -1;
  std::string path_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<Exchange> exchanges_;
};

}  // namespace roboclean::testing
