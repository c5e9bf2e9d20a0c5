// Small text helpers shared by the parsers of outside input.
#pragma once

#include <string_view>

namespace roboclean {

// @p s without leading and trailing spaces and tabs (HTTP's optional whitespace, CSV padding).
constexpr std::string_view trim_blanks(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

}  // namespace roboclean
