// The JSGF grammar a recogniser listens with, generated from the command language and the
// current zones, so that everything it can hear is something parse_command understands.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "agents/task.hpp"
#include "agents/zone.hpp"

namespace roboclean::speech {

struct GrammarInput {
  std::vector<Zone> zones;
  std::vector<RobotId> robots;
  /// The wake phrase, and the forms the recogniser may hear it as.
  std::vector<std::string> wake{"robo clean"};
  /// True for a word the recogniser can say (is in its dictionary); phrases with other words
  /// are left out and listed in GrammarOutput::skipped. Empty: every word is known.
  std::function<bool(std::string_view)> known_word;
};

struct GrammarOutput {
  std::string jsgf;  ///< "#JSGF V1.0; grammar roboclean;" with public <listening> and <woken>
  std::vector<std::string> skipped;  ///< zone phrases with words the recogniser cannot say
  std::vector<std::string> words;    ///< every word the grammar uses, sorted, unique
};

/// The grammar: the wake phrase (optional in <listening>, required in <woken>), then one command.
GrammarOutput make_grammar(const GrammarInput& input);

/// A zone phrase as the recogniser says it: lower case, digits as words ("line two").
std::string spoken_form(std::string_view phrase);

}  // namespace roboclean::speech
