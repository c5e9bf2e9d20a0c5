// The recogniser on speech synthesised with espeak-ng at test time: a command after the wake
// phrase is read with a confidence above the daemon's default threshold; sound the grammar cannot
// explain gets a low one, so the front end asks again instead of acting.
#include "speech/voice/recognizer.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "daemon/config/config.hpp"
#include "speech/language/grammar.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::speech;
using roboclean::testing::run_command;
using roboclean::testing::TempDir;

// 16 kHz 16-bit mono PCM of the WAV that the command @p make_wav writes to in.wav (espeak-ng or
// sox), padded with quiet as a microphone hears it.
std::vector<int16_t> pcm_of(const TempDir& dir, const std::string& make_wav) {
  auto made =
      run_command(make_wav + " && sox " + (dir / "in.wav") +
                  " -r 16000 -b 16 -c 1 -e signed -t raw " + (dir / "in.raw") + " pad 0.3 0.3");
  EXPECT_EQ(made.exit_code, 0) << made.output;
  std::ifstream in(dir / "in.raw", std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), {}};
  std::vector<int16_t> pcm(bytes.size() / 2);
  std::memcpy(pcm.data(), bytes.data(), pcm.size() * 2);
  return pcm;
}

std::vector<int16_t> said(const TempDir& dir, const std::string& sentence) {
  return pcm_of(dir, "espeak-ng -v en-us -w " + (dir / "in.wav") + " '" + sentence + "'");
}

class RecognizerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto made = Recognizer::make({});
    ASSERT_TRUE(made) << made.error().message;
    recognizer = std::move(*made);
    GrammarInput in;
    in.zones = {{1, "Oven hall", {"by the oven"}, {0, 0, 1, 1}},
                {2, "Line 2", {"next to the coffee roaster"}, {0, 0, 1, 1}}};
    in.robots = {1, 2};
    in.wake = recognizer->wake_forms();
    in.known_word = [this](std::string_view w) { return recognizer->knows(std::string(w)); };
    ASSERT_TRUE(recognizer->set_grammar(make_grammar(in).jsgf));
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

TEST_F(RecognizerTest, TalkAfterTheWakePhraseFitsTheGrammarBadlyAndIsBelowTheDefault) {
  double command = recognizer->recognize(said(dir, "robo clean, pause robot two")).confidence;
  Recognition talk = recognizer->recognize(
      said(dir, "robo clean, the supervisor wants the hygiene report by tomorrow"));
  EXPECT_LT(talk.confidence, threshold) << talk.raw;
  EXPECT_LT(talk.confidence, command / 2) << talk.raw;
}

TEST_F(RecognizerTest, NoiseWakesNothing) {
  Recognition r = recognizer->recognize(
      pcm_of(dir, "sox -n -r 16000 " + (dir / "in.wav") + " synth 2 brownnoise vol 0.3"));
  EXPECT_TRUE(!r.woke || r.confidence < threshold) << r.raw << " " << r.confidence;
  EXPECT_TRUE(r.woke || r.text.empty());
}

}  // namespace
