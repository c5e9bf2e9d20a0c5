// A real Chromium, headless, driven over the DevTools protocol on a pipe (--remote-debugging-pipe:
// JSON messages separated by NUL bytes on fds 3 and 4), for black-box tests of the dashboard.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "tests/support/eventually.hpp"

namespace roboclean::testing {

class HeadlessBrowser {
 public:
  // @p profile: an empty directory for the browser's profile.
  explicit HeadlessBrowser(const std::string& profile) {
    int to_browser[2], from_browser[2];
    if (::pipe2(to_browser, O_CLOEXEC) != 0 || ::pipe2(from_browser, O_CLOEXEC) != 0) {
      throw std::runtime_error("pipe2 failed");
    }
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(to_browser[0], 3);    // the browser reads commands from fd 3 ...
      ::dup2(from_browser[1], 4);  // ... and writes replies and events to fd 4
      int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      std::string dir = "--user-data-dir=" + profile;
      ::execlp("chromium", "chromium", "--headless", "--no-sandbox", "--disable-gpu",
               "--no-first-run", "--remote-debugging-pipe", dir.c_str(), "about:blank",
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(to_browser[0]);
    ::close(from_browser[1]);
    out_ = to_browser[1];
    in_ = from_browser[0];
  }
  ~HeadlessBrowser() {
    if (out_ >= 0) ::close(out_);
    if (in_ >= 0) ::close(in_);
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  HeadlessBrowser(const HeadlessBrowser&) = delete;
  HeadlessBrowser& operator=(const HeadlessBrowser&) = delete;

  // Sends one command and returns its "result"; throws on a protocol error or a 20 s timeout.
  nlohmann::json call(const std::string& method, nlohmann::json params = nlohmann::json::object(),
                      const std::string& session = "") {
    nlohmann::json msg = {{"id", ++last_id_}, {"method", method}, {"params", std::move(params)}};
    if (!session.empty()) msg["sessionId"] = session;
    std::string text = msg.dump();
    text.push_back('\0');
    if (::write(out_, text.data(), text.size()) != ssize_t(text.size())) {
      throw std::runtime_error("cannot write to the browser");
    }
    auto end = std::chrono::steady_clock::now() + scaled(std::chrono::seconds(20));
    for (;;) {
      nlohmann::json reply = next_message(end);
      if (!reply.contains("id") || reply["id"] != last_id_) continue;  // an event
      if (reply.contains("error")) throw std::runtime_error(method + ": " + reply["error"].dump());
      return reply["result"];
    }
  }

  // Opens @p url in a new tab; returns the session for evaluate().
  std::string open(const std::string& url) {
    auto target = call("Target.createTarget", {{"url", url}});
    auto attached =
        call("Target.attachToTarget", {{"targetId", target["targetId"]}, {"flatten", true}});
    return attached["sessionId"];
  }

  // Runs JavaScript in the page and returns its value (promises are awaited).
  nlohmann::json evaluate(const std::string& session, const std::string& expression) {
    auto r = call("Runtime.evaluate",
                  {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}},
                  session);
    if (r.contains("exceptionDetails")) {
      throw std::runtime_error("page threw: " + r["exceptionDetails"].dump());
    }
    return r["result"].value("value", nlohmann::json());
  }

  // The page as a device of that size would show it (CSS pixels).
  void set_viewport(const std::string& session, int width, int height) {
    call("Emulation.setDeviceMetricsOverride",
         {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}},
         session);
  }

  // Saves what the tab shows as a PNG; returns @p path.
  std::string screenshot(const std::string& session, const std::string& path) {
    auto shot = call("Page.captureScreenshot", {{"format", "png"}}, session);
    std::string png = base64_decode(shot["data"].get<std::string>());
    std::ofstream out(path, std::ios::binary);
    out.write(png.data(), std::streamsize(png.size()));
    if (!out) throw std::runtime_error("cannot write " + path);
    return path;
  }

  // Evaluates @p condition until it is true; false after scaled(@p timeout).
  bool wait_for(const std::string& session, const std::string& condition,
                std::chrono::milliseconds timeout) {
    return eventually([&] { return evaluate(session, "!!(" + condition + ")") == true; }, timeout);
  }

 private:
  static std::string base64_decode(const std::string& in) {
    std::string out;
    uint32_t acc = 0;
    int bits = 0;
    for (char c : in) {
      int v = c >= 'A' && c <= 'Z'   ? c - 'A'
              : c >= 'a' && c <= 'z' ? c - 'a' + 26
              : c >= '0' && c <= '9' ? c - '0' + 52
              : c == '+'             ? 62
              : c == '/'             ? 63
                                     : -1;
      if (v < 0) continue;
      acc = (acc << 6) | uint32_t(v);
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out += char((acc >> bits) & 0xFF);
      }
    }
    return out;
  }

  nlohmann::json next_message(std::chrono::steady_clock::time_point end) {
    for (;;) {
      if (auto nul = buffer_.find('\0'); nul != std::string::npos) {
        std::string text = buffer_.substr(0, nul);
        buffer_.erase(0, nul + 1);
        return nlohmann::json::parse(text);
      }
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      pollfd p{in_, POLLIN, 0};
      if (left.count() <= 0 || ::poll(&p, 1, int(left.count())) <= 0) {
        throw std::runtime_error("the browser did not answer");
      }
      char chunk[65536];
      ssize_t n = ::read(in_, chunk, sizeof chunk);
      if (n <= 0) throw std::runtime_error("the browser went away (is chromium installed?)");
      buffer_.append(chunk, size_t(n));
    }
  }

  pid_t pid_ = -1;
  int out_ = -1;
  int in_ = -1;
  int last_id_ = 0;
  std::string buffer_;
};

}  // namespace roboclean::testing
