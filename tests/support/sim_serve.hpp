// `roboclean sim serve` in the background: a Neato-compatible cloud over loopback HTTPS, and the
// robocleand config that points the Neato backend at it. Its robots outlive robocleand, as real
// ones do.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/eventually.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace roboclean::testing {

inline std::string whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `roboclean ARGS...` in a child process, its output in @p log; stopped (SIGTERM) and reaped
// when this goes away.
class RobocleanChild {
 public:
  RobocleanChild(const std::string& log, std::vector<std::string> args) {
    pid_ = ::fork();
    if (pid_ == 0) {
      int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      std::vector<char*> argv;
      static char name[] = "roboclean";
      argv.push_back(name);
      for (auto& a : args)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(roboclean_binary().c_str(), argv.data());
      ::_exit(127);
    }
  }
  ~RobocleanChild() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  RobocleanChild(const RobocleanChild&) = delete;
  RobocleanChild& operator=(const RobocleanChild&) = delete;

 private:
  pid_t pid_ = -1;
};

class SimServe {
 public:
  explicit SimServe(const TempDir& dir, const std::string& seed = "5")
      : dir_(dir),
        child_(dir / "sim-serve.log",
               {"sim", "serve", "--map", source_path("config/factory.map"), "--zones",
                source_path("config/factory.zones.toml"), "--port", "0", "--credentials-out",
                dir / "cloud.json", "--seed", seed, "--step-ms", "5"}) {}

  // The credentials file once the server listens (null on timeout).
  nlohmann::json wait_ready() {
    nlohmann::json creds;
    eventually(
        [&] {
          if (whole_file(dir_ / "sim-serve.log").find("credentials") == std::string::npos)
            return false;
          creds = nlohmann::json::parse(whole_file(dir_ / "cloud.json"), nullptr, false);
          return !creds.is_discarded();
        },
        std::chrono::seconds(10));
    return creds;
  }
  std::string output() const { return whole_file(dir_ / "sim-serve.log"); }

  // Writes the CA and the password file into the test dir and returns the [backend] and
  // [factory] sections for robocleand (the factory zones plus zone 60, a small one by robot 1's
  // base); `serials` gets the robots' serial numbers.
  std::string neato_config(const nlohmann::json& creds, std::vector<std::string>& serials) {
    dir_.write("ca.pem", creds["ca_pem"].get<std::string>());
    dir_.write("neato-password", creds["password"].get<std::string>() + "\n", 0600);
    for (const auto& r : creds["robots"])
      serials.push_back(r["serial"]);
    return "config_version = 1\n[backend]\nkind = \"neato\"\n[backend.neato]\n"
           "beehive_url = \"" +
           creds["beehive_url"].get<std::string>() + "\"\nnucleo_url = \"" +
           creds["nucleo_url"].get<std::string>() + "\"\nemail = \"" +
           creds["email"].get<std::string>() + "\"\npassword_file = \"" +
           (dir_ / "neato-password") + "\"\nca_file = \"" + (dir_ / "ca.pem") +
           "\"\nrobots = " + nlohmann::json(serials).dump() +
           "\ncreate_boundaries = true\n[factory]\nmap = \"" + source_path("config/factory.map") +
           "\"\nzones_file = \"" + source_path("config/factory.zones.toml") +
           "\"\n[[zones]]\nid = 60\nname = \"Base corner\"\nrect = [4, 6, 6, 8]\n";
  }

 private:
  const TempDir& dir_;
  RobocleanChild child_;
};

// `roboclean sim valetudo` on the factory map in a child process: Valetudo-compatible robots,
// each on its own loopback port and in a frame of its own.
class SimValetudo {
 public:
  explicit SimValetudo(const TempDir& dir)
      : dir_(dir),
        child_(dir / "sim-valetudo.log",
               {"sim", "valetudo", "--map", source_path("config/factory.map"), "--step-ms", "50"}) {
  }

  // The [backend] section it prints for @p robots robots ("" on timeout), with the factory's
  // map and zones and zone 60, a small one by robot 1's base.
  std::string config(size_t robots) {
    std::string text;
    eventually(
        [&] {
          text = output();
          size_t n = 0;
          for (size_t at = text.find("calibration = "); at != std::string::npos;
               at = text.find("calibration = ", at + 1))
            ++n;
          return n == robots && text.ends_with("]\n");
        },
        std::chrono::seconds(10));
    const size_t begin = text.find("[backend]");
    if (begin == std::string::npos) return {};
    return "config_version = 1\n" + text.substr(begin) +
           "[backend.valetudo]\npose_interval = \"100ms\"\n" + "[factory]\nmap = \"" +
           source_path("config/factory.map") + "\"\nzones_file = \"" +
           source_path("config/factory.zones.toml") +
           "\"\n[[zones]]\nid = 60\nname = \"Base corner\"\nrect = [4, 6, 6, 8]\n";
  }
  std::string output() const { return whole_file(dir_ / "sim-valetudo.log"); }

 private:
  const TempDir& dir_;
  RobocleanChild child_;
};

}  // namespace roboclean::testing
