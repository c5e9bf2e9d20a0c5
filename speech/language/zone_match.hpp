// Finding zones in words: exact names, aliases and "zone N" first (longest first), then what is
// left by the words that matter ("near the oven" finds "by the oven").
#pragma once

#include <string>
#include <vector>

#include "agents/zone.hpp"
#include "speech/language/words.hpp"

namespace roboclean::speech {

struct ZoneMatches {
  std::vector<ZoneId> zones;           ///< in the order said, no repeats
  std::vector<std::string> unmatched;  ///< pieces that name no zone
  std::vector<std::string> ambiguous;  ///< names of zones a piece could mean equally
};

class ZoneIndex {
 public:
  explicit ZoneIndex(const std::vector<Zone>& zones);

  /// The zones @p words name; pieces are separated by "and", "then", "plus" and exact matches.
  ZoneMatches find(const Words& words) const;

  /// Up to @p n zone names closest to @p words (by shared words, then by spelling).
  std::vector<std::string> closest(const Words& words, size_t n) const;

  /// Every phrase the zones can be called by, normalised ("oven hall", "zone 1").
  std::vector<std::string> phrases() const;

  const std::string& name_of(ZoneId id) const;

 private:
  struct Phrase {
    ZoneId zone = 0;
    Words words;
    Words content;  // without fillers
  };
  std::vector<Phrase> phrases_;
  std::vector<std::pair<ZoneId, std::string>> names_;
};

}  // namespace roboclean::speech
