// Debian's real mosquitto for tests: a generated config on free loopback ports, a password file
// made with mosquitto_passwd, an ACL, and TLS with a CA made for the test (openssl). Kill it,
// start it again on the same ports and files.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>

#include "tests/support/eventually.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace roboclean::testing {

// A port nobody listens on now (bound and released: mosquitto cannot bind port 0 and say so).
inline int free_loopback_port() {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

inline bool port_accepts(int port) {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(uint16_t(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

class MosquittoBroker {
 public:
  // users: name -> password. acl: the ACL file's text.
  MosquittoBroker(const TempDir& dir, std::map<std::string, std::string> users, std::string acl)
      : dir_(dir / "broker") {
    run("mkdir -p " + dir_);
    for (const auto& [user, password] : users) {
      run("mosquitto_passwd -b " + std::string(users.begin()->first == user ? "-c " : "") + dir_ +
          "/passwd " + user + " " + password);
    }
    write(dir_ + "/acl", acl);
    make_certificates();
    plain_port_ = free_loopback_port();
    tls_port_ = free_loopback_port();
    write(dir_ + "/mosquitto.conf",
          "user " + std::string(::getpwuid(::getuid())->pw_name) +
              "\nper_listener_settings false\nallow_anonymous false\npassword_file " + dir_ +
              "/passwd\nacl_file " + dir_ + "/acl\npersistence true\npersistence_location " + dir_ +
              "/\nlog_dest file " + dir_ + "/mosquitto.log\nlog_type all\n" + "listener " +
              std::to_string(plain_port_) + " 127.0.0.1\n" + "listener " +
              std::to_string(tls_port_) + " 127.0.0.1\ncafile " + dir_ + "/ca.crt\ncertfile " +
              dir_ + "/broker.crt\nkeyfile " + dir_ + "/broker.key\ntls_version tlsv1.2\n");
  }
  ~MosquittoBroker() { stop(SIGKILL); }

  void start() {
    pid_ = ::fork();
    if (pid_ == 0) {
      int fd = ::open((dir_ + "/stdout.log").c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::execlp("mosquitto", "mosquitto", "-c", (dir_ + "/mosquitto.conf").c_str(),
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    if (!eventually([&] { return port_accepts(plain_port_) && port_accepts(tls_port_); },
                    std::chrono::seconds(10))) {
      throw std::runtime_error(
          "mosquitto did not start: " +
          run("cat " + dir_ + "/stdout.log " + dir_ + "/mosquitto.log").output);
    }
  }
  // SIGTERM saves the persistent sessions and retained messages (persistence true); SIGKILL not.
  void stop(int sig = SIGTERM) {
    if (pid_ <= 0) return;
    ::kill(pid_, sig);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  int plain_port() const { return plain_port_; }
  int tls_port() const { return tls_port_; }
  std::string ca_file() const { return dir_ + "/ca.crt"; }
  std::string log() const { return run("cat " + dir_ + "/mosquitto.log").output; }

 private:
  static CommandResult run(const std::string& command) {
    auto r = run_command(command + " 2>&1");
    if (r.exit_code != 0) throw std::runtime_error(command + ": " + r.output);
    return r;
  }
  static void write(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::trunc) << text;
  }
  // A CA, and the broker's certificate for 127.0.0.1 signed by it.
  void make_certificates() {
    const std::string d = dir_ + "/";
    run("openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=roboclean-test-ca -keyout " +
        d + "ca.key -out " + d + "ca.crt");
    run("openssl req -newkey rsa:2048 -nodes -subj /CN=127.0.0.1 -keyout " + d +
        "broker.key -out " + d + "broker.csr");
    write(d + "san.ext", "subjectAltName=IP:127.0.0.1,DNS:localhost\n");
    run("openssl x509 -req -in " + d + "broker.csr -CA " + d + "ca.crt -CAkey " + d +
        "ca.key -CAcreateserial -days 2 -extfile " + d + "san.ext -out " + d + "broker.crt");
  }

  std::string dir_;
  int plain_port_ = 0;
  int tls_port_ = 0;
  pid_t pid_ = -1;
};

}  // namespace roboclean::testing
