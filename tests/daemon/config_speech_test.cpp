// [speech] and [[speech.microphone]]: absent means no voice; the values; each mistake located.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "daemon/config/config_load.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using namespace roboclean;
using namespace roboclean::config;

std::string speech_base() {
  std::string root = ROBOCLEAN_SOURCE_DIR;
  return "config_version = 1\n[backend.simulator]\nmap = \"" + root +
         "/config/factory.map\"\n[factory]\nzones_file = \"" + root +
         "/config/factory.zones.toml\"\n";
}

Result<DaemonConfig> load_speech(const roboclean::testing::TempDir& dir, const std::string& text) {
  LoadOptions o;
  o.path = dir.write("roboclean.toml", speech_base() + text);
  o.env.state_directory = dir / "state";
  return load_config(o);
}

TEST(SpeechConfig, AbsentMeansNoVoice) {
  roboclean::testing::TempDir dir;
  auto c = load_speech(dir, "");
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_FALSE(c->speech.enabled);
  EXPECT_TRUE(c->speech.microphones.empty());
}

TEST(SpeechConfig, MicrophonesAndFileReplies) {
  roboclean::testing::TempDir dir;
  ASSERT_EQ(::mkfifo((dir / "mic.fifo").c_str(), 0600), 0);
  dir.write("site.mllr", "1\n");  // the contents are the recogniser's to check
  auto c = load_speech(dir, R"(
[speech]
confidence = 0.25
adaptation = "site.mllr"
wake_threshold = 1e-50
reply_file = "reply.wav"
reply_text_file = "/tmp/reply.txt"
[[speech.microphone]]
id = "line2"
device = "alsa:plughw:1,0"
zone = 2
[[speech.microphone]]
id = "test"
file = "mic.fifo"
robot = 3
)");
  ASSERT_TRUE(c) << c.error().message;
  const SpeechSettings& s = c->speech;
  EXPECT_TRUE(s.enabled);
  EXPECT_DOUBLE_EQ(s.confidence, 0.25);
  EXPECT_DOUBLE_EQ(s.wake_threshold, 1e-50);
  EXPECT_EQ(s.wake_phrase, "robo clean");
  EXPECT_EQ(s.reply_file, dir / "reply.wav");  // beside the file that names it
  EXPECT_EQ(s.adaptation, dir / "site.mllr");
  EXPECT_EQ(s.reply_text_file, "/tmp/reply.txt");
  ASSERT_EQ(s.microphones.size(), 2u);
  EXPECT_EQ(s.microphones[0].device, "plughw:1,0");
  EXPECT_EQ(s.microphones[0].zone, ZoneId{2});
  EXPECT_EQ(s.microphones[1].file, dir / "mic.fifo");
  EXPECT_EQ(s.microphones[1].robot, RobotId{3});
}

TEST(SpeechConfig, MistakesAreLocated) {
  roboclean::testing::TempDir dir;
  auto c = load_speech(dir, R"(
[speech]
confidence = 2
reply = "hw:0"
adaptation = "absent.mllr"
[[speech.microphone]]
id = "a"
device = "plughw:1"
[[speech.microphone]]
id = "a"
file = "x.raw"
zone = 99
robot = 9
[[speech.microphone]]
id = "b"
)");
  ASSERT_FALSE(c);
  const std::string& m = c.error().message;
  EXPECT_THAT(m, HasSubstr(":8:14: speech.confidence: 2 is out of range"));
  EXPECT_THAT(m, HasSubstr(":9:9: speech.reply: \"hw:0\" is not \"alsa:NAME\""));
  EXPECT_THAT(m, HasSubstr(":10:14: speech.adaptation: " + (dir / "absent.mllr") +
                           ": No such file or directory"));
  EXPECT_THAT(m, HasSubstr(":13:10: speech.microphone[0].device: \"plughw:1\" is not"));
  EXPECT_THAT(m, HasSubstr(":15:6: speech.microphone[1].id: duplicate microphone id"));
  EXPECT_THAT(m, HasSubstr("speech.microphone[1].zone: no zone 99"));
  EXPECT_THAT(m, HasSubstr("speech.microphone[1].robot: robot 9 is not on the map"));
  EXPECT_THAT(m, HasSubstr("speech.microphone[2].device: missing"));
}

TEST(SpeechConfig, AMicrophoneFileMustBeThereAndBeAFileOrAFifo) {
  roboclean::testing::TempDir dir;
  dir.write("said.raw", std::string(320, '\0'));
  ::mkdir((dir / "folder").c_str(), 0700);
  auto c = load_speech(dir, R"([speech]
[[speech.microphone]]
id = "gone"
file = "gone.fifo"
[[speech.microphone]]
id = "folder"
file = "folder"
[[speech.microphone]]
id = "raw"
file = "said.raw"
)");
  ASSERT_FALSE(c);
  const std::string& m = c.error().message;
  EXPECT_THAT(m, HasSubstr(":9:8: speech.microphone[0].file: " + (dir / "gone.fifo") +
                           ": No such file or directory"));
  EXPECT_THAT(m, HasSubstr(":12:8: speech.microphone[1].file: " + (dir / "folder") +
                           ": not a regular file or a FIFO"));
  EXPECT_THAT(m, Not(HasSubstr("microphone[2]")));  // a regular file will do

  ASSERT_EQ(::mkfifo((dir / "gone.fifo").c_str(), 0600), 0);  // not opened: it would block
  ::rmdir((dir / "folder").c_str());
  dir.write("folder", "");
  auto fixed = load_speech(dir, R"([speech]
[[speech.microphone]]
id = "fifo"
file = "gone.fifo"
[[speech.microphone]]
id = "file"
file = "folder"
)");
  EXPECT_TRUE(fixed) << fixed.error().message;
}

TEST(SpeechConfig, AVoiceNeedsAMicrophone) {
  roboclean::testing::TempDir dir;
  auto c = load_speech(dir, "[speech]\nconfidence = 0.1\n");
  ASSERT_FALSE(c);
  EXPECT_THAT(c.error().message, HasSubstr("speech.microphone: no [[speech.microphone]]"));
}

}  // namespace
