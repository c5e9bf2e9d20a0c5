// Runs the real robocleand for black-box tests: a NOTIFY_SOCKET of our own to see READY=1 and
// friends, output captured to a file, and an HTTP client on its Unix socket.
#pragma once

#include <fcntl.h>
#include <httplib.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/eventually.hpp"

namespace roboclean::testing {

inline std::string robocleand_binary() {
  return std::string(ROBOCLEAN_BINARY_DIR) + "/daemon/robocleand";
}

// Reads robocleand's sd_notify datagrams on a thread of its own, as systemd does: a datagram
// socket nobody reads holds only a few (net.unix.max_dgram_qlen), and then robocleand's next
// notify blocks its executor. A long test must not freeze the daemon that way.
class NotifySocket {
 public:
  explicit NotifySocket(std::string path) : path_(std::move(path)) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    ::unlink(path_.c_str());
    ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    reader_ = std::thread([this] { read_all(); });
  }
  ~NotifySocket() {
    stop_ = true;
    reader_.join();
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  const std::string& path() const { return path_; }

  // Waits for a datagram containing `needle` that no earlier wait_for() has passed over;
  // returns it, or "" after scaled(`timeout`).
  std::string wait_for(const std::string& needle, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    std::string found;
    arrived_.wait_for(lock, scaled(timeout), [&] {
      while (cursor_ < messages_.size()) {
        const std::string& m = messages_[cursor_++];
        if (m.find(needle) != std::string::npos) {
          found = m;
          return true;
        }
      }
      return false;
    });
    return found;
  }
  // Forgets every datagram so far: the next wait_for() sees only later ones.
  void clear() {
    std::lock_guard lock(mutex_);
    messages_.clear();
    cursor_ = 0;
  }

 private:
  void read_all() {
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      char buf[4096];
      ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) continue;
      std::lock_guard lock(mutex_);
      messages_.emplace_back(buf, size_t(n));
      arrived_.notify_all();
    }
  }

  std::string path_;
  int fd_ = -1;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<std::string> messages_;
  size_t cursor_ = 0;
  std::atomic<bool> stop_{false};
  std::thread reader_;
};

class DaemonProcess {
 public:
  DaemonProcess(std::string config, std::string dir, std::map<std::string, std::string> env = {})
      : config_(std::move(config)),
        dir_(std::move(dir)),
        env_(std::move(env)),
        notify_(dir_ + "/notify.sock") {}
  ~DaemonProcess() { kill(SIGKILL); }

  void start() {
    std::string out = dir_ + "/robocleand.log";
    pid_ = ::fork();
    if (pid_ == 0) {
      int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::setenv("NOTIFY_SOCKET", notify_.path().c_str(), 1);
      ::unsetenv("JOURNAL_STREAM");
      for (const auto& [k, v] : env_)
        ::setenv(k.c_str(), v.c_str(), 1);
      ::execl(robocleand_binary().c_str(), "robocleand", "--config", config_.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  // Starts and waits for READY=1; returns the READY datagram ("" on timeout).
  std::string start_ready(std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
    start();
    return notify_.wait_for("READY=1", timeout);
  }
  void kill(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
    if (sig == SIGKILL) wait();
  }
  // Waits for the exit; returns the exit code (or 128 + signal).
  int wait() {
    if (pid_ <= 0) return exit_code_;
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return exit_code_;
  }
  NotifySocket& notify() { return notify_; }
  std::string output() const {
    std::ifstream in(dir_ + "/robocleand.log");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  pid_t pid() const { return pid_; }

 private:
  std::string config_;
  std::string dir_;
  std::map<std::string, std::string> env_;
  NotifySocket notify_;
  pid_t pid_ = -1;
  int exit_code_ = -1;
};

// The token robocleand made in its state directory, for the API's writes.
inline std::string api_token(const std::string& state_dir) {
  std::ifstream in(state_dir + "/api-token");
  std::string token;
  in >> token;
  return token;
}

inline std::unique_ptr<httplib::Client> unix_client(const std::string& socket) {
  auto c = std::make_unique<httplib::Client>(socket, 80);
  c->set_address_family(AF_UNIX);
  c->set_read_timeout(10, 0);
  return c;
}

}  // namespace roboclean::testing
