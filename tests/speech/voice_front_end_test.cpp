// The voice loop over a scripted microphone: when a FIFO's writer pauses mid-sentence the
// utterance is not cut, when it has been quiet as long as the end-pointer's stretch of quiet the
// utterance is heard without the input ending, and a microphone whose loop throws is counted and
// restarted.
#include "speech/voice/voice_front_end.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "tests/support/eventually.hpp"
#include "tests/support/synthesized_speech.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::speech;
using roboclean::testing::eventually;
using roboclean::testing::said;
using roboclean::testing::TempDir;

// Plays a script of reads: a chunk of samples, or a quiet read (0 samples, as a FIFO with no
// writer gives after its 100 ms wait); then the input ends. @p throws_first: the first read
// throws, as a broken driver or a bug below might.
class ScriptedInput : public AudioInput {
 public:
  struct Read {
    std::vector<int16_t> samples;  // empty: a quiet read
  };
  ScriptedInput(std::deque<Read> script, std::function<void()> at_end, bool throws_first = false)
      : script_(std::move(script)), at_end_(std::move(at_end)), throws_(throws_first) {}
  Result<size_t> read(std::span<int16_t> out) override {
    if (std::exchange(throws_, false)) throw std::runtime_error("capture driver fault");
    if (script_.empty()) {
      at_end_();
      return fail(Errc::NotFound, "script: end");
    }
    Read& r = script_.front();
    size_t n = std::min(out.size(), r.samples.size());
    std::copy_n(r.samples.begin(), n, out.begin());
    r.samples.erase(r.samples.begin(), r.samples.begin() + ptrdiff_t(n));
    if (r.samples.empty()) script_.pop_front();
    return n;
  }
  std::string describe() const override { return "script"; }

 private:
  std::deque<Read> script_;
  std::function<void()> at_end_;
  bool throws_;
};

struct Heard {
  std::mutex mutex;
  std::vector<std::string> sentences;
  size_t before_the_end = 0;  // sentences heard before the input ended
};

// Runs the front end over @p script until the input ends; what it carried out, and its counts.
VoiceFrontEnd::Counts listen(std::deque<ScriptedInput::Read> script, Heard& heard,
                             bool throws_first = false) {
  VoiceSettings settings;
  settings.confidence_threshold = 0.07;
  settings.microphones.resize(1);
  settings.microphones[0].id = "test";
  std::atomic<bool> ended = false;
  std::vector<std::unique_ptr<AudioInput>> inputs;
  inputs.push_back(std::make_unique<ScriptedInput>(
      std::move(script),
      [&] {
        std::lock_guard lock(heard.mutex);
        heard.before_the_end = heard.sentences.size();
        ended = true;
      },
      throws_first));
  auto made = VoiceFrontEnd::make(
      settings, std::move(inputs), nullptr,
      [&](const std::string& text, const MicrophoneSettings&) -> std::optional<std::string> {
        std::lock_guard lock(heard.mutex);
        heard.sentences.push_back(text);
        return "ok";
      });
  if (!made) {
    ADD_FAILURE() << made.error().message;
    return {};
  }
  (*made)->set_vocabulary({{1, "Oven hall", {"by the oven"}, {0, 0, 1, 1}}}, {1, 2});
  (*made)->start();
  // Bounded, so that a front end that stops reading fails the test instead of hanging it.
  EXPECT_TRUE(eventually([&] { return ended.load(); }, std::chrono::seconds(30)))
      << "the input never ended";
  (*made)->stop();  // joins: the flush at the end has run
  return (*made)->counts();
}

TEST(VoiceFrontEnd, AWriterThatPausesMidSentenceDoesNotCutTheUtterance) {
  TempDir dir;
  std::vector<int16_t> pcm = said(dir, "robo clean, clean the oven hall");
  ASSERT_GT(pcm.size(), size_t(kSampleRate));
  // The first half, a 200 ms stall of the writer, the rest.
  auto half = ptrdiff_t(pcm.size() / 2);
  std::deque<ScriptedInput::Read> script;
  script.push_back({{pcm.begin(), pcm.begin() + half}});
  script.insert(script.end(), 2, ScriptedInput::Read{});
  script.push_back({{pcm.begin() + half, pcm.end()}});
  Heard heard;
  listen(std::move(script), heard);
  EXPECT_EQ(heard.sentences, std::vector<std::string>{"clean the oven hall"});
}

TEST(VoiceFrontEnd, AFifoQuietAsLongAsTheEndOfSpeechEndsTheUtterance) {
  TempDir dir;
  std::vector<int16_t> pcm = said(dir, "robo clean, clean the oven hall");
  // 0.3 s of quiet after the speech: too little for the end-pointer on its own (0.6 s).
  std::deque<ScriptedInput::Read> script;
  script.push_back({pcm});
  script.insert(script.end(), size_t(EndpointSettings{}.end_frames / 10), ScriptedInput::Read{});
  Heard heard;
  listen(std::move(script), heard);
  EXPECT_EQ(heard.sentences, std::vector<std::string>{"clean the oven hall"});
  EXPECT_EQ(heard.before_the_end, 1u) << "heard only when the input ended";
}

TEST(VoiceFrontEnd, AMicrophoneWhoseReadThrowsIsCountedAndRestarted) {
  TempDir dir;
  std::vector<int16_t> pcm = said(dir, "robo clean, clean the oven hall");
  std::deque<ScriptedInput::Read> script;
  script.push_back({pcm});
  Heard heard;
  VoiceFrontEnd::Counts counts = listen(std::move(script), heard, true);
  EXPECT_EQ(counts.failures, 1u);
  EXPECT_EQ(heard.sentences, std::vector<std::string>{"clean the oven hall"})
      << "the microphone did not come back after the failure";
}

}  // namespace
