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

// A robocleand on the simulator with the given [speech] section (by default: a microphone FIFO
// and reply files).
std::string voice_config(const TempDir& dir, const std::string& speech = "") {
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
         "[speech]\n" +
         (speech.empty() ? "reply_file = \"" + (dir / "reply.wav") + "\"\nreply_text_file = \"" +
                               (dir / "reply.txt") +
                               "\"\n"
                               "[[speech.microphone]]\nid = \"roaster\"\nfile = \"" +
                               (dir / "mic.fifo") + "\"\n"
                         : speech);
}

// "robo clean, clean next to the coffee roaster urgently" as 16 kHz 16-bit mono PCM, with a
// little quiet around it as a microphone would hear.
// Without dither (-D): sox dithers at random, and a test must hear the same sound every run.
std::string synthesize_command(const TempDir& dir) {
  auto synth = run_command("espeak-ng -w " + (dir / "said.wav") +
                           " 'robo clean, clean next to the coffee roaster urgently' && sox " +
                           (dir / "said.wav") + " -D -r 16000 -b 16 -c 1 -e signed -t raw " +
                           (dir / "said.raw") + " pad 0.3 0.5");
  EXPECT_EQ(synth.exit_code, 0) << synth.output;
  std::ifstream in(dir / "said.raw", std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_all(int fd, const std::string& bytes) {
  for (size_t at = 0; at < bytes.size();) {
    ssize_t n = ::write(fd, bytes.data() + at, bytes.size() - at);
    ASSERT_GT(n, 0);
    at += size_t(n);
  }
}

// The spoken tasks, once the first has left the queue.
json spoken_tasks(const TempDir& dir, const std::string& token) {
  json tasks = json::array();
  eventually(
      [&] {
        auto r = unix_client(dir / "api.sock")
                     ->Get("/api/v1/tasks?origin=speech", {{"Authorization", "Bearer " + token}});
        if (!r || r->status != 200) return false;
        tasks = json::parse(r->body);
        return !tasks.empty() && tasks[0]["state"] != "queued";
      },
      scaled(10s));
  return tasks;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(RobocleandVoice, SpokenUrgentTaskIsAllocatedAndTheReplySpoken) {
  TempDir dir;
  std::string audio = synthesize_command(dir);
  ASSERT_GT(audio.size(), 16000u);
  ASSERT_EQ(::mkfifo((dir / "mic.fifo").c_str(), 0600), 0);
  DaemonProcess daemon(dir.write("roboclean.toml", voice_config(dir)), dir.path());
  ASSERT_NE(daemon.start_ready(scaled(10s)), "") << daemon.output();

  int fd = ::open((dir / "mic.fifo").c_str(), O_WRONLY);
  ASSERT_GE(fd, 0);
  write_all(fd, audio);
  ::close(fd);

  std::string token = api_token(dir / "state");
  json tasks = spoken_tasks(dir, token);
  ASSERT_EQ(tasks.size(), 1u) << tasks.dump() << "\n" << daemon.output();
  json task = tasks[0];
  ASSERT_NE(task["state"], "queued") << task.dump();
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

// The same through ALSA, so that the capture and playback code the plant's PC runs is the code
// under test. libasound's own file plugin stands in for the sound card: capture reads a FIFO
// (paced by the writer), playback writes a file, both over the null device.
TEST(RobocleandVoice, AnAlsaMicrophoneAndLoudspeakerCarryTheSameCommand) {
  TempDir dir;
  std::string audio = synthesize_command(dir);
  ASSERT_GT(audio.size(), 16000u);
  ASSERT_EQ(::mkfifo((dir / "mic.fifo").c_str(), 0600), 0);
  // Held open for writing from here on: the plugin's open of the FIFO does not wait for a
  // writer, and its reads wait for data instead of seeing the end of the file.
  int fd = ::open((dir / "mic.fifo").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  std::string alsa_config =
      dir.write("asound.conf",
                "pcm.robomic {\n  type file\n  slave.pcm { type null }\n  file \"/dev/null\"\n"
                "  infile \"" +
                    (dir / "mic.fifo") +
                    "\"\n  format \"raw\"\n}\n"
                    "pcm.robospeaker {\n  type file\n  slave.pcm { type null }\n  file \"" +
                    (dir / "played.raw") + "\"\n  format \"raw\"\n}\n");
  std::string config = dir.write(
      "roboclean.toml",
      voice_config(dir,
                   "reply = \"alsa:robospeaker\"\n[[speech.microphone]]\nid = \"roaster\"\n"
                   "device = \"alsa:robomic\"\n"));
  DaemonProcess daemon(config, dir.path(), {{"ALSA_CONFIG_PATH", alsa_config}});
  ASSERT_NE(daemon.start_ready(scaled(10s)), "") << daemon.output();

  write_all(fd, audio + std::string(32000, '\0'));  // and a second of quiet: the utterance ends
  json tasks = spoken_tasks(dir, api_token(dir / "state"));
  ASSERT_EQ(tasks.size(), 1u) << tasks.dump() << "\n" << daemon.output();
  EXPECT_EQ(tasks[0]["zone"], 2);
  EXPECT_EQ(tasks[0]["priority"], 0);
  // The reply went to the loudspeaker: more than half a second of 16 kHz 16-bit sound.
  EXPECT_TRUE(eventually([&] { return read_all(dir / "played.raw").size() > 16000u; }, scaled(5s)))
      << read_all(dir / "played.raw").size() << " bytes played\n"
      << daemon.output();
  ::close(fd);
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

TEST(RobocleandVoice, ADamagedAdaptationTransformStopsTheStartWithItsLine) {
  TempDir dir;
  ASSERT_EQ(::mkfifo((dir / "mic.fifo").c_str(), 0600), 0);
  std::string transform = dir.write("site.mllr", "1\n3\n13\n1 0 0\n");  // cut short
  std::string config = dir.write("roboclean.toml",
                                 voice_config(dir,
                                              "adaptation = \"site.mllr\"\nreply = \"none\"\n"
                                              "[[speech.microphone]]\nid = \"roaster\"\nfile = \"" +
                                                  (dir / "mic.fifo") + "\"\n"));
  DaemonProcess daemon(config, dir.path());
  daemon.start();
  EXPECT_EQ(daemon.wait(), 78) << daemon.output();  // EX_CONFIG: systemd does not restart it
  EXPECT_THAT(daemon.output(), ::testing::HasSubstr("speech adaptation: " + transform +
                                                    ":4: the file ends before row 1 of stream "
                                                    "1's matrix"));
}

}  // namespace
