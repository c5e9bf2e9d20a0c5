// Where the spoken replies go: espeak-ng to an ALSA playback device, or files (the reply as a
// WAV file and/or its text appended to a file) for tests and headless machines.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/result.hpp"

namespace roboclean::speech {

/// Says one reply. speak() may be called from several microphone threads.
class SpeechOutput {
 public:
  virtual ~SpeechOutput() = default;
  virtual Result<void> speak(const std::string& text) = 0;
};

struct SynthesizedSpeech {
  std::vector<int16_t> samples;
  int sample_rate = 22'050;
};

/// @p text as speech with espeak-ng (voice e.g. "en-us"); serialised, espeak-ng is global.
Result<SynthesizedSpeech> synthesize(const std::string& text, const std::string& voice);

/// Speaks through ALSA playback device @p device ("default").
Result<std::unique_ptr<SpeechOutput>> open_alsa_output(const std::string& device,
                                                       const std::string& voice);
/// Writes every reply as a WAV file at @p wav_path (replaced each time; empty: none) and appends
/// its text as one line to @p text_path (empty: none).
std::unique_ptr<SpeechOutput> open_file_output(const std::string& wav_path,
                                               const std::string& text_path,
                                               const std::string& voice);

}  // namespace roboclean::speech
