// PocketSphinx (Debian 12: 0.8+5prealpha) on one utterance of 16 kHz 16-bit mono PCM: a keyword
// search for the wake phrase, then the command grammar (JSGF) with a confidence.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "base/result.hpp"

namespace roboclean::speech {

struct RecognizerSettings {
  std::string hmm = "/usr/share/pocketsphinx/model/en-us/en-us";
  std::string dict = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";
  std::string wake = "robo clean";
  double wake_threshold = 1e-40;  ///< the keyword search's -kws_threshold (lower: more eager)
};

struct Recognition {
  bool woke = false;             ///< the wake phrase was heard
  std::string text;              ///< the grammar's best path, without the wake phrase; may be empty
  double confidence = 0.0;       ///< 0..1, the grammar path's posterior in the lattice
  double score_per_frame = 0.0;  ///< the path's acoustic score per 10 ms frame (log 1.0001)
};

class Recognizer {
 public:
  static Result<std::unique_ptr<Recognizer>> make(const RecognizerSettings& settings);
  ~Recognizer();
  Recognizer(const Recognizer&) = delete;
  Recognizer& operator=(const Recognizer&) = delete;

  /// Replaces the command grammar (a JSGF document).
  Result<void> set_grammar(const std::string& jsgf);
  /// True when the dictionary has @p word.
  bool knows(const std::string& word) const;
  /// Decodes one utterance.
  Recognition recognize(std::span<const int16_t> pcm);

 private:
  struct Impl;
  explicit Recognizer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace roboclean::speech
