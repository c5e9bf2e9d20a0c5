// Where a microphone's sound comes from: an ALSA capture device or a file/FIFO of 16 kHz 16-bit
// mono PCM (tests, recordings). Both deliver the same samples to the voice loop.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "base/result.hpp"

namespace roboclean::speech {

inline constexpr int kSampleRate = 16'000;

/// One audio source. read() is called from one thread only.
class AudioInput {
 public:
  virtual ~AudioInput() = default;
  /// Up to @p out.size() samples, waiting at most about 100 ms. 0 samples: nothing arrived in
  /// that time (a quiet FIFO). An error with Errc::NotFound: the source has ended (a file's end).
  virtual Result<size_t> read(std::span<int16_t> out) = 0;
  /// What it reads, for the log ("alsa:default", "file:/tmp/mic.raw").
  virtual std::string describe() const = 0;
};

/// ALSA capture at 16 kHz mono S16 (plug conversion by ALSA), e.g. "default" or "plughw:1,0".
Result<std::unique_ptr<AudioInput>> open_alsa_input(const std::string& device);
/// Raw PCM from a regular file (ends at its end) or a FIFO (never ends; quiet while no writer).
Result<std::unique_ptr<AudioInput>> open_file_input(const std::string& path);

}  // namespace roboclean::speech
