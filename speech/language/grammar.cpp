#include "speech/language/grammar.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>
#include <sstream>

#include "speech/language/words.hpp"

namespace roboclean::speech {
namespace {

std::string alternatives(const std::vector<std::string>& items) {
  return fmt::format("({})", fmt::join(items, " | "));
}

}  // namespace

std::string spoken_form(std::string_view phrase) {
  // to_words turns number words into digits; the recogniser needs them spelled.
  Words spelled;
  for (const auto& w : to_words(phrase)) {
    if (auto n = as_number(w); n && *n <= 99) {
      std::istringstream in(number_in_words(*n));
      for (std::string part; in >> part;)
        spelled.push_back(part);
    } else {
      spelled.push_back(w);
    }
  }
  return join(spelled);
}

GrammarOutput make_grammar(const GrammarInput& in) {
  GrammarOutput out;
  std::set<std::string> words;
  auto known = [&](const std::string& phrase) {
    if (!in.known_word) return true;
    std::istringstream s(phrase);
    for (std::string w; s >> w;)
      if (!in.known_word(w)) return false;
    return true;
  };

  std::vector<std::string> zones;
  for (const auto& z : in.zones) {
    std::vector<std::string> phrases{spoken_form(z.name)};
    for (const auto& a : z.aliases)
      phrases.push_back(spoken_form(a));
    phrases.push_back("zone " + spoken_form(std::to_string(z.id)));
    for (auto& p : phrases) {
      if (p.empty()) continue;
      if (!known(p)) {
        out.skipped.push_back(p);
        continue;
      }
      if (std::find(zones.begin(), zones.end(), p) == zones.end()) zones.push_back(p);
    }
  }
  std::vector<std::string> robots;
  for (RobotId r : in.robots)
    robots.push_back("robot " + spoken_form(std::to_string(r)));
  if (robots.empty()) robots.push_back("robot one");

  std::ostringstream g;
  g << "#JSGF V1.0;\ngrammar roboclean;\n";
  // <listening> decides whether the wake phrase was said; <woken> reads the command once the
  // keyword search has heard it (in one search the wake path can lose to another early on). A
  // "please" before the command only after the wake phrase: on its own it sounds like "clean"
  // and took the place of "robo clean, clean …" for British voices (speech/README.md).
  g << "public <listening> = [<wake> [please]] <command> [please];\n";
  g << "public <woken> = <wake> [please] <command> [please];\n";
  g << "<wake> = " << alternatives(in.wake) << ";\n";
  g << "<command> = <clean> | <cancel> | <query> | <control> | <answer>;\n";
  g << "<zone> = [the] "
    << alternatives(zones.empty() ? std::vector<std::string>{"zone one"} : zones) << ";\n";
  g << "<zones> = <zone> (and <zone>)*;\n";
  g << "<robot> = " << alternatives(robots) << ";\n";
  g << "<team> = everyone | all robots | the team;\n";
  g << "<verb> = clean | hoover | vacuum | sweep;\n";
  g << "<hour> = one | two | three | four | five | six | seven | eight | nine | ten | eleven | "
       "twelve;\n";
  g << "<count> = five | ten | fifteen | twenty | thirty | forty | forty five | sixty | ninety;\n";
  g << "<urgency> = urgently | right away | immediately | priority (zero | one | two | three | "
       "four | five);\n";
  g << "<deadline> = by <hour> [(thirty | o'clock | am | pm)] | by noon | within <count> minutes "
       "| within (an | one) hour | within (two | three) hours | within half an hour;\n";
  g << "<clean> = [<robot>] [don't] <verb> (<zones> | here) [<urgency>] [<deadline>] [<urgency>] "
       "| <verb> <zones> with <robot>;\n";
  g << "<cancel> = cancel [the] <zones> [task] | cancel task <count>;\n";
  g << "<query> = where is <robot> | what is <robot> doing | how much battery does <robot> have "
       "| what is left to clean | are there any allergen alerts | any allergen alerts | team "
       "status | what is the team doing | where are you | battery status;\n";
  g << "<control> = (pause | resume | stop) [<robot> | <team>] | stop cleaning | <robot> (pause "
       "| resume | stop | go home) | send (<robot> | <team>) home | (go home | return to base);\n";
  g << "<answer> = yes | no | never mind;\n";
  out.jsgf = g.str();

  // Every word, for the dictionary check and the docs.
  std::string body = out.jsgf.substr(out.jsgf.find("public"));
  std::string cur;
  bool in_rule = false;
  for (char c : body) {
    if (c == '<') in_rule = true;
    if (!in_rule && ((c >= 'a' && c <= 'z') || c == '\'')) {
      cur += c;
    } else {
      if (!cur.empty() && cur != "public") words.insert(cur);
      cur.clear();
    }
    if (c == '>') in_rule = false;
  }
  out.words.assign(words.begin(), words.end());
  return out;
}

}  // namespace roboclean::speech
