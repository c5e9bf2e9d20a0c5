// A private dbus-daemon for one test binary (never the system or session bus).
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace roboclean::testing {

class PrivateBus {
 public:
  PrivateBus() {
    char tmpl[] = "/tmp/nirlink-bus-XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    std::string conf = dir_ + "/bus.conf";
    std::ofstream(conf) << "<!DOCTYPE busconfig PUBLIC \"-//freedesktop//DTD D-Bus Bus "
                           "Configuration 1.0//EN\"\n"
                           " \"http://www.freedesktop.org/standards/dbus/1.0/busconfig.dtd\">\n"
                           "<busconfig><type>session</type>\n"
                           "<listen>unix:path="
                        << dir_
                        << "/bus</listen><auth>EXTERNAL</auth>\n"
                           "<policy context=\"default\"><allow send_destination=\"*\"/>"
                           "<allow own=\"*\"/><allow receive_sender=\"*\"/></policy>\n"
                           "</busconfig>\n";
    int out[2];
    if (::pipe(out) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      ::close(out[0]);
      std::string config_arg = "--config-file=" + conf;
      ::execlp("dbus-daemon", "dbus-daemon", config_arg.c_str(), "--nofork", "--print-address=1",
               nullptr);
      ::_exit(127);
    }
    ::close(out[1]);
    char buf[512];
    ssize_t n = ::read(out[0], buf, sizeof buf - 1);  // the daemon prints once it listens
    ::close(out[0]);
    if (n > 0) {
      address_.assign(buf, static_cast<size_t>(n));
      while (!address_.empty() && (address_.back() == '\n' || address_.back() == '\r')) {
        address_.pop_back();
      }
    }
  }
  ~PrivateBus() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  PrivateBus(const PrivateBus&) = delete;
  PrivateBus& operator=(const PrivateBus&) = delete;

  const std::string& address() const { return address_; }

 private:
  std::string dir_;
  std::string address_;
  pid_t pid_ = -1;
};

}  // namespace roboclean::testing
