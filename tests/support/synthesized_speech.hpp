// Speech for the voice tests, synthesised at test time: 16 kHz 16-bit mono PCM as a microphone
// hears it, converted without dither (sox -D) so the same bytes every run.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace roboclean::testing {

/// The PCM of the WAV that the command @p make_wav writes to in.wav (espeak-ng or sox), padded
/// with 0.3 s of quiet each side.
inline std::vector<int16_t> pcm_of(const TempDir& dir, const std::string& make_wav) {
  auto made =
      run_command(make_wav + " && sox " + (dir / "in.wav") +
                  " -D -r 16000 -b 16 -c 1 -e signed -t raw " + (dir / "in.raw") + " pad 0.3 0.3");
  EXPECT_EQ(made.exit_code, 0) << made.output;
  std::ifstream in(dir / "in.raw", std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), {}};
  std::vector<int16_t> pcm(bytes.size() / 2);
  std::memcpy(pcm.data(), bytes.data(), pcm.size() * 2);
  return pcm;
}

/// @p sentence in espeak-ng's default American voice.
inline std::vector<int16_t> said(const TempDir& dir, const std::string& sentence) {
  return pcm_of(dir, "espeak-ng -v en-us -w " + (dir / "in.wav") + " '" + sentence + "'");
}

}  // namespace roboclean::testing
