#include "speech/language/words.hpp"

#include <algorithm>
#include <array>
#include <charconv>

namespace roboclean::speech {
namespace {

constexpr std::array<std::string_view, 20> kUnits = {
    "zero",     "one",     "two",     "three",     "four",     "five",    "six",
    "seven",    "eight",   "nine",    "ten",       "eleven",   "twelve",  "thirteen",
    "fourteen", "fifteen", "sixteen", "seventeen", "eighteen", "nineteen"};
constexpr std::array<std::string_view, 8> kTens = {"twenty", "thirty",  "forty",  "fifty",
                                                   "sixty",  "seventy", "eighty", "ninety"};

std::optional<int64_t> unit_value(std::string_view w) {
  for (size_t i = 0; i < kUnits.size(); ++i)
    if (kUnits[i] == w) return int64_t(i);
  if (w == "oh") return std::nullopt;  // "three oh five" is a time, left to the deadline parser
  return std::nullopt;
}

std::optional<int64_t> tens_value(std::string_view w) {
  for (size_t i = 0; i < kTens.size(); ++i)
    if (kTens[i] == w) return int64_t(20 + 10 * i);
  return std::nullopt;
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
bool is_alpha(char c) {
  return c >= 'a' && c <= 'z';
}

// Raw words: letters and digits, "3:30" kept whole, letter/digit boundaries split.
Words split(std::string_view text) {
  Words out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(std::move(cur));
    cur.clear();
  };
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    if (c == '\'') continue;  // "don't" -> "dont", "where's" -> "wheres"
    if (c == ':' && !cur.empty() && is_digit(cur.back()) && i + 1 < text.size() &&
        is_digit(text[i + 1])) {
      cur += c;
      continue;
    }
    if (is_digit(c) || is_alpha(c)) {
      if (!cur.empty() && (is_digit(c) != is_digit(cur.back())) && cur.back() != ':') flush();
      cur += c;
    } else {
      flush();
    }
  }
  flush();
  return out;
}

}  // namespace

Words to_words(std::string_view text) {
  Words raw = split(text);
  Words out;
  for (size_t i = 0; i < raw.size(); ++i) {
    const std::string& w = raw[i];
    if (auto t = tens_value(w)) {
      int64_t v = *t;
      if (i + 1 < raw.size()) {
        if (auto u = unit_value(raw[i + 1]); u && *u >= 1 && *u <= 9) {
          v += *u;
          ++i;
        }
      }
      out.push_back(std::to_string(v));
    } else if (auto u = unit_value(w)) {
      out.push_back(std::to_string(*u));
    } else if (w == "p" || w == "a") {
      // "p m" / "a m" as spoken letters ("3 p.m.")
      if (i + 1 < raw.size() && raw[i + 1] == "m" && !out.empty() && as_number(out.back())) {
        out.push_back(w + "m");
        ++i;
      } else {
        out.push_back(w);
      }
    } else {
      out.push_back(w);
    }
  }
  return out;
}

std::string join(const Words& words, size_t from, size_t to) {
  std::string out;
  for (size_t i = from; i < std::min(to, words.size()); ++i) {
    if (!out.empty()) out += ' ';
    out += words[i];
  }
  return out;
}

std::optional<int64_t> as_number(std::string_view word) {
  if (word.empty() || word.size() > 9) return std::nullopt;
  int64_t v = 0;
  auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc() || end != word.data() + word.size()) return std::nullopt;
  return v;
}

std::string number_in_words(int64_t n) {
  if (n < 0 || n > 99) return std::to_string(n);
  if (n < 20) return std::string(kUnits[size_t(n)]);
  std::string out(kTens[size_t(n / 10 - 2)]);
  if (n % 10 != 0) out += " " + std::string(kUnits[size_t(n % 10)]);
  return out;
}

bool is_filler(std::string_view w) {
  static constexpr std::array<std::string_view, 30> kFillers = {
      "the",  "a",    "an",    "by",    "next",   "to",     "near",   "at",    "in",     "on",
      "of",   "area", "along", "under", "beside", "around", "please", "up",    "and",    "also",
      "side", "over", "there", "that",  "this",   "bit",    "part",   "whole", "entire", "close"};
  return std::find(kFillers.begin(), kFillers.end(), w) != kFillers.end();
}

}  // namespace roboclean::speech
