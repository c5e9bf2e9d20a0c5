// The end-pointer on synthetic sound: tone bursts in low noise are cut into utterances.
#include "speech/voice/endpointer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using roboclean::speech::Endpointer;

// @p seconds of a 440 Hz tone at @p amplitude over noise of about 30 RMS.
void append(std::vector<int16_t>& out, double seconds, double amplitude, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 30.0);
  size_t n = size_t(seconds * 16000);
  for (size_t i = 0; i < n; ++i) {
    double v = amplitude * std::sin(2 * M_PI * 440.0 * double(out.size()) / 16000.0) + noise(rng);
    out.push_back(int16_t(std::clamp(v, -32768.0, 32767.0)));
  }
}

TEST(Endpointer, CutsTwoUtterancesAndDropsAClank) {
  std::mt19937 rng(7);
  std::vector<int16_t> audio;
  append(audio, 1.0, 0, rng);
  append(audio, 1.5, 5000, rng);  // an utterance, with a short pause inside
  append(audio, 0.2, 0, rng);
  append(audio, 0.5, 5000, rng);
  append(audio, 1.0, 0, rng);
  append(audio, 0.05, 8000, rng);  // a clank: too short
  append(audio, 1.0, 0, rng);
  append(audio, 0.8, 3000, rng);  // the second utterance, ends with the input
  Endpointer e;
  std::vector<std::vector<int16_t>> got;
  // Odd-sized pieces, as a FIFO delivers them.
  for (size_t at = 0; at < audio.size(); at += 777) {
    size_t n = std::min<size_t>(777, audio.size() - at);
    for (auto& u : e.push(std::span<const int16_t>(audio.data() + at, n)))
      got.push_back(std::move(u));
  }
  EXPECT_TRUE(e.in_speech());
  got.push_back(e.flush());
  ASSERT_EQ(got.size(), 2u);
  double first = double(got[0].size()) / 16000;
  EXPECT_GT(first, 2.2);  // both parts, the pause, the pre-roll
  EXPECT_LT(first, 3.2);  // and up to the trailing quiet, not the clank
  double second = double(got[1].size()) / 16000;
  EXPECT_GT(second, 0.8);
  EXPECT_LT(second, 1.2);
  EXPECT_LT(e.noise_floor(), 100.0);
}

TEST(Endpointer, QuietInputMakesNothing) {
  std::mt19937 rng(3);
  std::vector<int16_t> audio;
  append(audio, 3.0, 0, rng);
  Endpointer e;
  EXPECT_TRUE(e.push(audio).empty());
  EXPECT_TRUE(e.flush().empty());
}

}  // namespace
