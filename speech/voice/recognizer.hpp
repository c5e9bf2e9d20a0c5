// PocketSphinx (Debian 12: 0.8+5prealpha) on one utterance of 16 kHz 16-bit mono PCM: a keyword
// search for the wake phrase, then the command grammar (JSGF), then a confidence from a free
// phone loop over the same audio.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "speech/language/grammar.hpp"

namespace roboclean::speech {

struct RecognizerSettings {
  std::string hmm = "/usr/share/pocketsphinx/model/en-us/en-us";
  std::string dict = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";
  /// An MLLR transform of the model's means to the speakers and microphones on site
  /// (tools/speech/adapt.py makes one); empty: the model as it is.
  std::string mllr;
  std::string wake = "robo clean";
  double wake_threshold = 1e-40;  ///< the keyword search's -kws_threshold (lower: more eager)
  /// Also woken when the command grammar's best path starts with the wake phrase with at least
  /// this confidence (the keyword search misses some voices); above 1: the keyword search only.
  /// On by default: on the benchmark corpus it takes intent accuracy from 45 % to 60 %
  /// (speech/README.md).
  double grammar_wake_confidence = 0.0;
  /// More pronunciations of the wake phrase's first word ("R OW B AH"), each one more keyword
  /// search; empty by default.
  std::vector<std::string> wake_variants;
  /// How the decoder may write the wake phrase: espeak's and many speakers' "robo" comes out as
  /// "robot". The grammar accepts each form, and a path starting with any of them wakes.
  std::vector<std::string> wake_heard_as{"robot clean"};
  /// The decoder's beams (-beam and -pbeam; -wbeam). PocketSphinx's defaults (1e-48, 7e-29)
  /// prune the right path of about a fifth of the corpus' commands: no hypothesis at all.
  double beam = 1e-80;
  double word_beam = 1e-60;
  /// The word insertion factor (-wip; PocketSphinx's default 0.65 is a penalty). Above 1 it
  /// favours paths of more words: with the penalty, a short path ("no", "pause") plus fillers
  /// beat the whole command for one utterance in ten. From 5 up, "urgently" starts to come out
  /// as "and zone three" (speech/README.md has the figures).
  double word_insertion = 3.0;
};

struct Recognition {
  bool woke = false;             ///< the wake phrase was heard
  bool woke_by_keyword = false;  ///< by the keyword search (else by the grammar, or not)
  std::string text;              ///< the grammar's best path, without the wake phrase; may be empty
  std::string raw;               ///< the grammar's best path as decoded (for logs)
  /// 0..1: how well the path explains the audio next to the best free phone sequence (their
  /// acoustic likelihood ratio per 10 ms frame); 0 when nothing woke.
  double confidence = 0.0;
};

class Recognizer {
 public:
  static Result<std::unique_ptr<Recognizer>> make(const RecognizerSettings& settings);
  ~Recognizer();
  Recognizer(const Recognizer&) = delete;
  Recognizer& operator=(const Recognizer&) = delete;

  /// Replaces the command grammar (a JSGF document).
  Result<void> set_grammar(const std::string& jsgf);
  /// Makes the command grammar for @p zones and @p robots with this recogniser's wake forms and
  /// dictionary, and loads it; the grammar made (GrammarOutput::skipped: phrases left out).
  Result<GrammarOutput> load_command_grammar(std::vector<Zone> zones, std::vector<RobotId> robots);
  /// The wake phrase and the forms it may be heard as, for the grammar.
  std::vector<std::string> wake_forms() const;
  /// The length of the wake phrase form @p text starts with; 0 for none.
  size_t wake_prefix(const std::string& text) const;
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
