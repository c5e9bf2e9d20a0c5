// The recogniser on speech synthesised with espeak-ng at test time: a command after the wake
// phrase is read with a confidence above the daemon's default threshold; sound the grammar cannot
// explain gets a low one, so the front end asks again instead of acting.
#include "speech/voice/recognizer.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "daemon/config/config.hpp"
#include "tests/support/synthesized_speech.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::speech;
using roboclean::testing::pcm_of;
using roboclean::testing::said;
using roboclean::testing::TempDir;

class RecognizerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto made = Recognizer::make({});
    ASSERT_TRUE(made) << made.error().message;
    recognizer = std::move(*made);
    ASSERT_TRUE(recognizer->load_command_grammar(
        {{1, "Oven hall", {"by the oven"}, {0, 0, 1, 1}},
         {2, "Line 2", {"next to the coffee roaster"}, {0, 0, 1, 1}}},
        {1, 2}));
  }
  TempDir dir;
  std::unique_ptr<Recognizer> recognizer;
  double threshold = config::SpeechSettings{}.confidence;
};

TEST_F(RecognizerTest, ACommandAfterTheWakePhraseIsReadWithAConfidenceAboveTheDefault) {
  Recognition r = recognizer->recognize(said(dir, "robo clean, clean the oven hall"));
  EXPECT_TRUE(r.woke);
  EXPECT_EQ(r.text, "clean the oven hall") << r.raw;
  EXPECT_GE(r.confidence, threshold);
  EXPECT_LE(r.confidence, 1.0);
}

// Talk after the wake phrase is forced into some command by the grammar; its confidence is
// lower than a command's, but not low enough for the default threshold to turn it away (these
// six score 0.07 to 0.20, the six commands 0.17 to 0.40): the threshold is for noise and
// mumbling, not for a sentence said to the robot on purpose (speech/README.md).
TEST_F(RecognizerTest, TalkAfterTheWakePhraseScoresWellBelowCommands) {
  auto median_confidence = [&](std::vector<const char*> sentences) {
    std::vector<double> c;
    for (const char* s : sentences)
      c.push_back(recognizer->recognize(said(dir, std::string("robo clean, ") + s)).confidence);
    std::sort(c.begin(), c.end());
    return (c[c.size() / 2 - 1] + c[c.size() / 2]) / 2;
  };
  double talk = median_confidence(
      {"the supervisor wants the hygiene report by tomorrow",
       "the delivery truck is late again this morning", "has anyone seen my safety glasses",
       "we are out of hairnets in the changing room", "lunch is at half past twelve today",
       "the forklift battery needs charging before the night shift"});
  double commands =
      median_confidence({"pause robot two", "clean the oven hall", "where is robot one",
                         "send robot two home", "team status", "stop cleaning"});
  EXPECT_LT(talk, commands / 2) << "talk " << talk << ", commands " << commands;
  EXPECT_GE(commands, 2 * threshold) << commands;
}

TEST_F(RecognizerTest, NoiseWakesNothing) {
  Recognition r = recognizer->recognize(
      pcm_of(dir, "sox -n -r 16000 " + (dir / "in.wav") + " synth 2 brownnoise vol 0.3"));
  EXPECT_TRUE(!r.woke || r.confidence < threshold) << r.raw << " " << r.confidence;
  EXPECT_TRUE(r.woke || r.text.empty());
}

// An adaptation transform is applied, not just read: the identity changes nothing, one that moves
// every mean far off makes the same command unrecognisable; a damaged file is refused by name.
std::string transform(const TempDir& dir, const std::string& name, double offset) {
  std::string t = "1\n3\n";
  for (int stream = 0; stream < 3; ++stream) {
    t += "13\n";
    for (int row = 0; row < 13; ++row) {
      for (int col = 0; col < 13; ++col)
        t += row == col ? "1 " : "0 ";
      t += "\n";
    }
    for (int i = 0; i < 13; ++i)
      t += fmt::format("{} ", offset);
    t += "\n";
    for (int i = 0; i < 13; ++i)
      t += "1 ";
    t += "\n";
  }
  return dir.write(name, t);
}

TEST(RecognizerAdaptation, ATransformIsAppliedAndADamagedOneRefusedByName) {
  TempDir dir;
  auto recognise = [&](const std::string& mllr) {
    RecognizerSettings s;
    s.mllr = mllr;
    auto made = Recognizer::make(s);
    EXPECT_TRUE(made) << made.error().message;
    if (!made) return std::string("(not made)");
    EXPECT_TRUE((*made)->load_command_grammar({{1, "Oven hall", {}, {0, 0, 1, 1}}}, {}));
    Recognition r = (*made)->recognize(said(dir, "robo clean, clean the oven hall"));
    return r.woke ? r.text : std::string("(not woken)");
  };
  EXPECT_EQ(recognise(transform(dir, "identity.mllr", 0)), "clean the oven hall");
  EXPECT_NE(recognise(transform(dir, "far.mllr", 40)), "clean the oven hall");

  std::string damaged = dir.write("damaged.mllr", "1\n3\n13\n1 0 0\n");
  RecognizerSettings s;
  s.mllr = damaged;
  auto made = Recognizer::make(s);
  ASSERT_FALSE(made);
  EXPECT_EQ(made.error().message, "speech adaptation: " + damaged +
                                      ":4: the file ends before row 1 of stream 1's matrix");
  s.mllr = dir / "absent.mllr";
  made = Recognizer::make(s);
  ASSERT_FALSE(made);
  EXPECT_EQ(made.error().message,
            "speech adaptation: " + (dir / "absent.mllr") + ": No such file or directory");
}

}  // namespace
