// End to end through the voice: a sentence synthesised with espeak-ng at test time is written to
// a running robocleand's microphone FIFO; the daemon hears it, queues and allocates the task and
// writes the spoken reply (WAV) and its text to the reply files.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/daemon_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
using namespace roboclean::testing;
using namespace std::chrono_literals;

std::string voice_config(const TempDir& dir) {
  return "config_version = 1\n"
         "[backend.simulator]\nmap = \"" +
         source_path("config/factory.map") +
         "\"\nstep_period = \"20ms\"\n"
         "[factory]\nzones_file = \"" +
         source_path("config/factory.zones.toml") +
         "\"\n"
         "[fleet]\npoll_interval = \"200ms\"\n"
         "[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
         (dir / "api.sock") + "\"\n[paths]\nstate_dir = \"" + (dir / "state") +
         "\"\n"
         "[speech]\nreply_file = \"" +
         (dir / "reply.wav") + "\"\nreply_text_file = \"" + (dir / "reply.txt") +
         "\"\n"
         "[[speech.microphone]]\nid = \"roaster\"\nfile = \"" +
         (dir / "mic.fifo") + "\"\n";
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(RobocleandVoice, SpokenUrgentTaskIsAllocatedAndTheReplySpoken) {
  TempDir dir;
  // 16 kHz 16-bit mono, with a little quiet around it as a microphone would hear.
  auto synth = run_command("espeak-ng -w " + (dir / "said.wav") +
                           " 'robo clean, clean next to the coffee roaster urgently' && sox " +
                           (dir / "said.wav") + " -r 16000 -b 16 -c 1 -e signed -t raw " +
                           (dir / "said.raw") + " pad 0.3 0.5");
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  ASSERT_EQ(::mkfifo((dir / "mic.fifo").c_str(), 0600), 0);
  DaemonProcess daemon(dir.write("roboclean.toml", voice_config(dir)), dir.path());
  ASSERT_NE(daemon.start_ready(scaled(10s)), "") << daemon.output();

  std::string audio = read_all(dir / "said.raw");
  ASSERT_GT(audio.size(), 16000u);
  int fd = ::open((dir / "mic.fifo").c_str(), O_WRONLY);
  ASSERT_GE(fd, 0);
  for (size_t at = 0; at < audio.size();) {
    ssize_t n = ::write(fd, audio.data() + at, audio.size() - at);
    ASSERT_GT(n, 0);
    at += size_t(n);
  }
  ::close(fd);

  std::ifstream token_in(dir / "state/api-token");
  std::string token;
  token_in >> token;
  json task;
  bool allocated = eventually(
      [&] {
        auto r = unix_client(dir / "api.sock")
                     ->Get("/api/v1/tasks?origin=speech", {{"Authorization", "Bearer " + token}});
        if (!r || r->status != 200) return false;
        json tasks = json::parse(r->body);
        if (tasks.size() != 1) return false;
        task = tasks[0];
        return task["state"] != "queued";
      },
      scaled(10s));
  ASSERT_TRUE(allocated) << task.dump() << "\n" << daemon.output();
  EXPECT_EQ(task["zone"], 2);
  EXPECT_EQ(task["priority"], 0);
  EXPECT_NE(task["state"], "failed");

  ASSERT_TRUE(eventually([&] { return !read_all(dir / "reply.txt").empty(); }, scaled(5s)))
      << daemon.output();
  EXPECT_NE(read_all(dir / "reply.txt").find("Line 2"), std::string::npos)  // zone 2
      << read_all(dir / "reply.txt");
  std::string wav = read_all(dir / "reply.wav");
  ASSERT_GT(wav.size(), 44u + 8000u);  // a header and more than a moment of speech
  EXPECT_EQ(wav.substr(0, 4), "RIFF");
  EXPECT_EQ(wav.substr(8, 4), "WAVE");

  // The counts follow: one utterance heard, woken and carried out, in /status and /metrics.
  auto status =
      unix_client(dir / "api.sock")->Get("/api/v1/status", {{"Authorization", "Bearer " + token}});
  ASSERT_TRUE(status && status->status == 200);
  json voice = json::parse(status->body)["voice"];
  EXPECT_EQ(voice["enabled"], true) << voice.dump();
  EXPECT_GE(voice["utterances"].get<int>(), 1) << voice.dump();
  EXPECT_GE(voice["woken"].get<int>(), 1) << voice.dump();
  EXPECT_GE(voice["carried_out"].get<int>(), 1) << voice.dump();
  auto metrics =
      unix_client(dir / "api.sock")->Get("/metrics", {{"Authorization", "Bearer " + token}});
  ASSERT_TRUE(metrics && metrics->status == 200);
  auto counter = [&](const std::string& name) {
    size_t at = metrics->body.find("\n" + name + " ");
    return at == std::string::npos ? -1 : std::stoll(metrics->body.substr(at + name.size() + 2));
  };
  EXPECT_GE(counter("roboclean_voice_utterances_total"), 1) << metrics->body;
  EXPECT_GE(counter("roboclean_voice_commands_total"), 1) << metrics->body;
}

TEST(RobocleandVoice, AMissingMicrophoneFifoIsRefusedWithItsPlaceBeforeStarting) {
  TempDir dir;
  std::string config = dir.write("roboclean.toml", voice_config(dir));  // no mic.fifo made
  auto r = run_command(robocleand_binary() + " --config " + config + " --check-config");
  EXPECT_EQ(r.exit_code, 78) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr(config + ":19:8: speech.microphone[0].file: " +
                                             (dir / "mic.fifo") + ": No such file or directory"));
  DaemonProcess daemon(config, dir.path());
  daemon.start();
  EXPECT_EQ(daemon.wait(), 78) << daemon.output();
}

}  // namespace
