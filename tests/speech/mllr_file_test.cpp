// The MLLR transform check: what mllr_solve writes for the en-us model passes; a file of another
// shape, a short one, one with a number that is not finite, or one with more after the end is
// refused with its line, before PocketSphinx's reader (which trusts the counts) sees it.
#include "speech/voice/mllr_file.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {

using namespace roboclean::speech;
using ::testing::HasSubstr;

const std::vector<int> kEnUs = {13, 13, 13};

// An identity transform (A = I, b = 0, h = 1) with @p classes and the given streams.
std::string identity(const std::vector<int>& streams, int classes = 1) {
  std::string t = fmt::format("{}\n{}\n", classes, streams.size());
  for (int size : streams) {
    t += fmt::format("{}\n", size);
    for (int row = 0; row < size; ++row)
      for (int col = 0; col < size; ++col)
        t += fmt::format("{}{}", row == col ? "1.0" : "0.0", col + 1 == size ? " \n" : " ");
    for (int i = 0; i < size; ++i)
      t += "0.0 ";
    t += "\n";
    for (int i = 0; i < size; ++i)
      t += "1.0 ";
    t += "\n";
  }
  return t;
}

std::string error_of(const std::string& text, const std::vector<int>& streams = kEnUs) {
  auto r = check_mllr(text, "site.mllr", streams);
  return r ? "" : r.error().message;
}

TEST(MllrFile, AWellFormedTransformOfTheModelsShapePasses) {
  EXPECT_EQ(error_of(identity(kEnUs)), "");
  EXPECT_EQ(error_of(identity({39}), {39}), "");
  EXPECT_EQ(error_of("\r\n" + identity(kEnUs) + "\n\n"), "");  // blank lines either side
}

TEST(MllrFile, AnotherShapeIsRefusedNamingTheCountAndLine) {
  EXPECT_EQ(error_of(identity(kEnUs, 2)),
            "site.mllr:1: the number of classes is 2; this model needs 1");
  EXPECT_EQ(error_of(identity({13, 13})),
            "site.mllr:2: the number of feature streams is 2; this model needs 3");
  EXPECT_EQ(error_of(identity({39}), kEnUs),
            "site.mllr:2: the number of feature streams is 1; this model needs 3");
  EXPECT_EQ(error_of(identity({13, 13, 12})),
            "site.mllr:35: the size of stream 3 is 12; this model needs 13");
}

TEST(MllrFile, AShortOrDamagedFileIsRefusedWithItsLine) {
  std::string t = identity(kEnUs);
  // Cut in the second stream's matrix: line 2 + 16 (first stream) + 1 (its size) + 4 rows.
  size_t cut = 0;
  for (int line = 0; line < 2 + 16 + 1 + 4; ++line)
    cut = t.find('\n', cut) + 1;
  EXPECT_EQ(
      error_of(t.substr(0, cut)),
      fmt::format("site.mllr:{}: the file ends before row 5 of stream 2's matrix", 2 + 16 + 1 + 4));
  EXPECT_EQ(error_of(""), "site.mllr:1: the file ends before the number of classes");
  std::string nan = t;
  nan.replace(nan.find("0.0"), 3, "nan");
  EXPECT_THAT(error_of(nan),
              HasSubstr("site.mllr:4: row 1 of stream 1's matrix: \"nan\" is not a finite number"));
  std::string huge = t;
  huge.replace(huge.rfind("1.0"), 3, "1e999");
  EXPECT_THAT(error_of(huge),
              HasSubstr("stream 3's variance scale: \"1e999\" is not a finite number"));
  EXPECT_THAT(error_of(t + "0.5\n"), HasSubstr("more after the last stream's transform"));
  EXPECT_THAT(error_of(t + "\n0.5\n"), HasSubstr("site.mllr:52: more after"))
      << "the line of what follows, past blank lines";
  EXPECT_THAT(error_of(std::string("1\n3\n13\n\x01\x02")),
              HasSubstr("site.mllr:4: row 1 of stream 1's matrix"));
}

TEST(MllrFile, StreamSizesComeFromTheModelsSubvectorSpec) {
  EXPECT_EQ(stream_sizes_of("0-12/13-25/26-38", 39).value(), kEnUs);
  EXPECT_EQ(stream_sizes_of("", 39).value(), std::vector<int>{39});
  for (const char* bad : {"0-12/14-25", "1-12", "0-12/", "12-0", "a-b", "0-99999", "0"})
    EXPECT_FALSE(stream_sizes_of(bad, 39)) << bad;
}

}  // namespace
