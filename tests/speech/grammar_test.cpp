// The recogniser's grammar follows the zones and leaves out words it cannot say.
#include "speech/language/grammar.hpp"

#include <gtest/gtest.h>

#include "speech/language/parser.hpp"

namespace roboclean::speech {
namespace {

TEST(SpeechGrammar, NamesEveryZonePhraseSpelledOut) {
  GrammarInput in;
  in.zones = {{2, "Line 2", {"next to the coffee roaster"}, {0, 0, 1, 1}},
              {12, "Dispatch", {}, {0, 0, 1, 1}}};
  in.robots = {1, 2};
  GrammarOutput g = make_grammar(in);
  EXPECT_TRUE(g.jsgf.starts_with("#JSGF V1.0;"));
  EXPECT_NE(g.jsgf.find("line two"), std::string::npos);
  EXPECT_NE(g.jsgf.find("next to the coffee roaster"), std::string::npos);
  EXPECT_NE(g.jsgf.find("zone twelve"), std::string::npos);
  EXPECT_NE(g.jsgf.find("robot two"), std::string::npos);
  EXPECT_NE(g.jsgf.find("robo clean"), std::string::npos);
  EXPECT_TRUE(std::binary_search(g.words.begin(), g.words.end(), "dispatch"));
  EXPECT_TRUE(g.skipped.empty());
}

TEST(SpeechGrammar, TheWakeRuleHasEveryFormOfTheConfiguredPhraseAndNoOther) {
  GrammarInput in;
  in.zones = {{1, "Oven hall", {}, {0, 0, 1, 1}}};
  in.wake = {"hey mop", "hey mob"};
  GrammarOutput g = make_grammar(in);
  EXPECT_NE(g.jsgf.find("<wake> = (hey mop | hey mob);"), std::string::npos) << g.jsgf;
  EXPECT_NE(g.jsgf.find("public <listening> = [<wake> [please]] <command> [please];"),
            std::string::npos)
      << g.jsgf;
  EXPECT_NE(g.jsgf.find("public <woken> = <wake> [please] <command> [please];"), std::string::npos)
      << g.jsgf;
  EXPECT_EQ(g.jsgf.find("robo clean"), std::string::npos) << g.jsgf;
  EXPECT_TRUE(std::binary_search(g.words.begin(), g.words.end(), "mob"));
}

TEST(SpeechGrammar, LeavesOutPhrasesWithUnknownWords) {
  GrammarInput in;
  in.zones = {{1, "Oven hall", {"by the zyxxo"}, {0, 0, 1, 1}}};
  in.known_word = [](std::string_view w) { return w != "zyxxo"; };
  GrammarOutput g = make_grammar(in);
  EXPECT_EQ(g.skipped, std::vector<std::string>{"by the zyxxo"});
  EXPECT_EQ(g.jsgf.find("zyxxo"), std::string::npos);
  EXPECT_NE(g.jsgf.find("oven hall"), std::string::npos);
}

TEST(SpeechGrammar, AZoneAliasCannotWriteGrammarSyntax) {
  // Aliases come from the config and the API; JSGF's own characters must not reach the grammar.
  GrammarInput in;
  in.zones = {{1, "Oven hall", {"x); public <evil> = (<wake>* | \"\\ {tag} /9/ [y"}, {0, 0, 1, 1}}};
  GrammarOutput g = make_grammar(in);
  size_t at = g.jsgf.find("<zone> = [the] (");
  ASSERT_NE(at, std::string::npos) << g.jsgf;
  std::string rule = g.jsgf.substr(at, g.jsgf.find('\n', at) - at);
  EXPECT_EQ(rule, "<zone> = [the] (oven hall | x public evil wake tag nine y | zone one);");
  EXPECT_EQ(g.jsgf.find("<evil>"), std::string::npos);
}

TEST(SpeechGrammar, SpokenFormsParseBackToTheSameZone) {
  ParseContext c;
  c.zones = {{2, "Line 2", {}, {0, 0, 1, 1}}, {21, "Bay 21", {}, {0, 0, 1, 1}}};
  EXPECT_EQ(spoken_form("Line 2"), "line two");
  EXPECT_EQ(spoken_form("Bay 21"), "bay twenty one");
  EXPECT_EQ(describe(parse_command("clean " + spoken_form("Bay 21"), c)), "clean zones=21");
  EXPECT_EQ(describe(parse_command("clean " + spoken_form("Line 2"), c)), "clean zones=2");
}

}  // namespace
}  // namespace roboclean::speech
