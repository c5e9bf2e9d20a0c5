// tools/speech/adapt.py end to end: recordings of one British voice (espeak-ng's Received
// Pronunciation, the corpus' hardest) and their transcripts make a transform that the recogniser
// loads, and with it more of that voice's commands, other sentences than the recordings', are
// read right (here 1 of 8 without, 8 with). Mistakes in the list, and a recording that is not
// sound, are refused with their line.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "speech/voice/recognizer.hpp"
#include "tests/support/process.hpp"
#include "tests/support/synthesized_speech.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::speech;
using roboclean::testing::pcm_of;
using roboclean::testing::run_command;
using roboclean::testing::TempDir;
using ::testing::HasSubstr;

const std::string kAdapt = std::string(ROBOCLEAN_SOURCE_DIR) + "/tools/speech/adapt.py";
const char* kVoice = "en-gb-x-rp";

// Writes @p sentence said by kVoice at @p speed words a minute as NAME.wav (16 kHz, quiet
// either side, no dither).
void record(const TempDir& dir, const std::string& name, const std::string& sentence, int speed) {
  auto made = run_command(fmt::format(
      "espeak-ng -v {} -s {} -w {} '{}' && sox {} -D -r 16000 -b 16 -c 1 -e signed {} pad 0.3 0.3",
      kVoice, speed, dir / "tmp.wav", sentence, dir / "tmp.wav", dir / (name + ".wav")));
  ASSERT_EQ(made.exit_code, 0) << made.output;
}

// How many of @p commands ("robo clean, " + each) the recogniser with @p mllr reads right.
int read_right(const TempDir& dir, const std::string& mllr,
               const std::vector<std::string>& commands) {
  RecognizerSettings s;
  s.mllr = mllr;
  auto made = Recognizer::make(s);
  EXPECT_TRUE(made) << made.error().message;
  if (!made) return -1;
  EXPECT_TRUE(
      (*made)->load_command_grammar({{1, "Oven hall", {"by the oven"}, {0, 0, 1, 1}},
                                     {2, "Line 2", {"next to the coffee roaster"}, {0, 0, 1, 1}},
                                     {3, "Packing aisle", {}, {0, 0, 1, 1}},
                                     {4, "Flour silo", {}, {0, 0, 1, 1}}},
                                    {1, 2, 3}));
  int right = 0;
  for (const auto& command : commands) {
    Recognition r =
        (*made)->recognize(pcm_of(dir, fmt::format("espeak-ng -v {} -s 175 -w {} 'robo clean, {}'",
                                                   kVoice, dir / "in.wav", command)));
    right += r.woke && r.text == command;
  }
  return right;
}

TEST(AdaptTool, RecordingsOfAVoiceMakeATransformThatReadsMoreOfItsCommandsRight) {
  TempDir dir;
  const std::vector<std::string> enrolled = {
      "clean the mixer bay",    "clean the roaster floor", "clean the west wall urgently",
      "robot two pause",        "resume robot one",        "send robot three home",
      "where is robot two",     "cancel the flour silo",   "any allergen alerts",
      "what is the team doing", "sweep the oven hall",     "clean zone two and zone four"};
  std::string list;
  int n = 0;
  for (int speed : {160, 190}) {
    for (const auto& command : enrolled) {
      std::string name = fmt::format("r{}", n++);
      record(dir, name, "robo clean, " + command, speed);
      list += name + ".wav\trobo clean, " + command + "\n";
    }
  }
  std::string list_file = dir.write("list.tsv", "# a site's enrollment\n" + list);
  auto adapted = run_command(kAdapt + " " + list_file + " " + (dir / "site.mllr"));
  ASSERT_EQ(adapted.exit_code, 0) << adapted.output;
  EXPECT_THAT(adapted.output, HasSubstr("site.mllr from "));

  // Other commands than the enrolled ones, at another speed.
  const std::vector<std::string> commands = {"clean the oven hall",
                                             "clean next to the coffee roaster urgently",
                                             "pause robot two",
                                             "send robot one home",
                                             "clean the packing aisle",
                                             "what is robot two doing",
                                             "robot three clean the oven hall",
                                             "clean zone three"};
  int before = read_right(dir, "", commands);
  int after = read_right(dir, dir / "site.mllr", commands);
  EXPECT_GE(after, before + 2) << "read right: " << before << " without, " << after << " with";
  EXPECT_GE(after, int(commands.size()) - 1) << after;
}

TEST(AdaptTool, MistakesInTheListAreRefusedWithTheirLine) {
  TempDir dir;
  dir.write("a.wav", "");  // there, but not looked at: the list is checked first
  std::string list = dir.write("list.tsv",
                               "a.wav\trobo clean, clean the oven hall\n"
                               "a.wav robo clean, no tab\n"
                               "\n"
                               "gone.wav\trobo clean, clean the oven hall\n"
                               "a.wav\trobo clean, clean the zzqxv hall\n"
                               "a.wav\t...\n");
  auto r = run_command(kAdapt + " " + list + " " + (dir / "out.mllr"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(list + ":2: no tab between the recording and what was said"));
  EXPECT_THAT(r.output, HasSubstr(list + ":4: " + (dir / "gone.wav") + ": no such file"));
  EXPECT_THAT(r.output, HasSubstr(list + ":5: not in the dictionary: zzqxv"));
  EXPECT_THAT(r.output, HasSubstr(list + ":6: nothing said"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr(":1:")));
  EXPECT_FALSE(std::ifstream(dir / "out.mllr").good()) << "nothing written";

  // A list without mistakes whose second recording is not sound: named by its line, nothing
  // written.
  record(dir, "good", "robo clean, clean the oven hall", 175);
  dir.write("damaged.wav", "RIFF\x10\0\0\0WAVEjunk");
  std::string damaged = dir.write("damaged.tsv",
                                  "good.wav\trobo clean, clean the oven hall\n"
                                  "damaged.wav\trobo clean, clean the oven hall\n");
  r = run_command(kAdapt + " " + damaged + " " + (dir / "out.mllr"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(damaged + ":2: " + (dir / "damaged.wav") +
                                  ": not a recording sox can read"));
  EXPECT_FALSE(std::ifstream(dir / "out.mllr").good()) << "nothing written";

  auto usage = run_command(kAdapt);
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_THAT(usage.output, HasSubstr("usage: tools/speech/adapt.py LIST.tsv OUT.mllr"));
}

}  // namespace
