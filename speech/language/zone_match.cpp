#include "speech/language/zone_match.hpp"

#include <algorithm>
#include <set>

namespace roboclean::speech {
namespace {

std::string singular(std::string_view w) {
  if (w.size() > 3 && w.back() == 's' && w[w.size() - 2] != 's') w.remove_suffix(1);
  return std::string(w);
}

bool same_word(std::string_view a, std::string_view b) {
  return a == b || singular(a) == singular(b);
}

bool is_separator(std::string_view w) {
  return w == "and" || w == "then" || w == "plus";
}

// Levenshtein distance, capped inputs (zone names are short).
size_t edit_distance(std::string_view a, std::string_view b) {
  a = a.substr(0, 64);
  b = b.substr(0, 64);
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j)
    prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

ZoneIndex::ZoneIndex(const std::vector<Zone>& zones) {
  auto add = [&](ZoneId id, const Words& words) {
    if (words.empty()) return;
    Phrase p{id, words, {}};
    for (const auto& w : words)
      if (!is_filler(w) && w != "zone") p.content.push_back(w);
    phrases_.push_back(std::move(p));
  };
  for (const auto& z : zones) {
    names_.emplace_back(z.id, z.name);
    add(z.id, to_words(z.name));
    for (const auto& a : z.aliases)
      add(z.id, to_words(a));
    add(z.id, Words{"zone", std::to_string(z.id)});
  }
  // Longest first, so "by the packing line" wins over "packing".
  std::stable_sort(phrases_.begin(), phrases_.end(), [](const Phrase& a, const Phrase& b) {
    return a.words.size() > b.words.size();
  });
}

const std::string& ZoneIndex::name_of(ZoneId id) const {
  static const std::string none;
  for (const auto& [zid, name] : names_)
    if (zid == id) return name;
  return none;
}

std::vector<std::string> ZoneIndex::phrases() const {
  std::vector<std::string> out;
  for (const auto& p : phrases_)
    out.push_back(join(p.words));
  return out;
}

ZoneMatches ZoneIndex::find(const Words& words) const {
  ZoneMatches out;
  // Each word: the zone an exact phrase gave it, or -1 (free), or -2 (a separator).
  std::vector<int64_t> owner(words.size(), -1);
  std::vector<std::pair<size_t, ZoneId>> hits;  // (position, zone)
  for (const auto& p : phrases_) {
    const size_t n = p.words.size();
    for (size_t i = 0; i + n <= words.size(); ++i) {
      bool match = true;
      for (size_t k = 0; k < n && match; ++k)
        match = owner[i + k] == -1 && same_word(words[i + k], p.words[k]);
      if (!match) continue;
      for (size_t k = 0; k < n; ++k)
        owner[i + k] = p.zone;
      hits.emplace_back(i, p.zone);
    }
  }
  // The free pieces between exact matches and separators, matched by their words that matter.
  Words piece;
  size_t piece_at = 0;
  auto flush = [&] {
    Words content;
    for (const auto& w : piece)
      if (!is_filler(w)) content.push_back(w);
    piece.clear();
    if (content.empty()) return;
    // A bare number is a zone id ("clean 3").
    if (content.size() == 1 && as_number(content[0])) {
      for (const auto& [id, name] : names_) {
        if (std::to_string(id) == content[0]) {
          hits.emplace_back(piece_at, id);
          return;
        }
      }
    }
    struct Score {
      size_t matched = 0;
      double fraction = 0;
    };
    std::vector<std::pair<ZoneId, Score>> best;  // best score per zone
    for (const auto& p : phrases_) {
      if (p.content.empty()) continue;
      size_t m = 0;
      for (const auto& c : p.content)
        m += std::any_of(content.begin(), content.end(),
                         [&](const std::string& w) { return same_word(w, c); });
      if (m == 0) continue;
      Score s{m, double(m) / double(p.content.size())};
      auto it = std::find_if(best.begin(), best.end(), [&](auto& b) { return b.first == p.zone; });
      if (it == best.end()) {
        best.emplace_back(p.zone, s);
      } else if (s.matched > it->second.matched ||
                 (s.matched == it->second.matched && s.fraction > it->second.fraction)) {
        it->second = s;
      }
    }
    if (best.empty()) {
      out.unmatched.push_back(join(content));
      return;
    }
    auto better = [](const Score& a, const Score& b) {
      return a.matched != b.matched ? a.matched > b.matched : a.fraction > b.fraction;
    };
    std::stable_sort(best.begin(), best.end(),
                     [&](auto& a, auto& b) { return better(a.second, b.second); });
    if (best.size() > 1 && !better(best[0].second, best[1].second)) {
      for (const auto& [id, s] : best)
        if (!better(best[0].second, s)) out.ambiguous.push_back(name_of(id));
      return;
    }
    hits.emplace_back(piece_at, best[0].first);
  };
  for (size_t i = 0; i < words.size(); ++i) {
    if (owner[i] != -1 || is_separator(words[i])) {
      flush();
      continue;
    }
    if (piece.empty()) piece_at = i;
    piece.push_back(words[i]);
  }
  flush();
  std::stable_sort(hits.begin(), hits.end(), [](auto& a, auto& b) { return a.first < b.first; });
  for (const auto& [at, id] : hits)
    if (std::find(out.zones.begin(), out.zones.end(), id) == out.zones.end())
      out.zones.push_back(id);
  return out;
}

std::vector<std::string> ZoneIndex::closest(const Words& words, size_t n) const {
  std::string said = join(words);
  std::vector<std::pair<double, ZoneId>> scored;
  std::set<ZoneId> seen;
  for (const auto& p : phrases_) {
    size_t shared = 0;
    for (const auto& c : p.content)
      shared += std::any_of(words.begin(), words.end(),
                            [&](const std::string& w) { return same_word(w, c); });
    double distance = double(edit_distance(said, join(p.words))) /
                      double(std::max<size_t>(1, std::max(said.size(), join(p.words).size())));
    scored.emplace_back(double(shared) * -10.0 + distance, p.zone);
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](auto& a, auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (const auto& [score, id] : scored) {
    if (out.size() >= n) break;
    if (seen.insert(id).second) out.push_back(name_of(id));
  }
  return out;
}

}  // namespace roboclean::speech
