// Words as the parser sees them: lower case, punctuation gone, apostrophes dropped ("don't" ->
// "dont"), "3pm" split into "3 pm", and number words as digits ("twenty one" -> "21").
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace roboclean::speech {

using Words = std::vector<std::string>;

/// Splits and normalises @p text (any bytes; non-ASCII bytes separate words).
Words to_words(std::string_view text);

/// The words joined by single spaces.
std::string join(const Words& words, size_t from = 0, size_t to = SIZE_MAX);

/// A word of digits (at most 9) as a number.
std::optional<int64_t> as_number(std::string_view word);

/// @p n (0..99) in words: "twenty one".
std::string number_in_words(int64_t n);

/// Words that carry no meaning for finding a zone ("the", "by", "next", "to").
bool is_filler(std::string_view word);

}  // namespace roboclean::speech
