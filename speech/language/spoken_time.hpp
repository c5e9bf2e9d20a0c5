// Deadlines in spoken words ("by 3 pm", "within 20 minutes"), for the command parser.
#pragma once

#include <optional>
#include <string>

#include "base/time.hpp"
#include "speech/language/words.hpp"

namespace roboclean::speech {

/// Finds a deadline in @p w, removes its words and returns it as a time after @p now. Sets
/// @p bad (and returns nullopt) for one that cannot be meant, such as "within 0 minutes".
std::optional<TimePoint> take_deadline(Words& w, TimePoint now, std::string& bad);

}  // namespace roboclean::speech
